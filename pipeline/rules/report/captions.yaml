# Figure captions of the snakemake report: the paper's claim, the number measured here and
# the verdict, as in docs/figures.md (keep the two together when a number moves).
janssen_moments:
  claim: "Exact moments of the stochastic Janssen equations; printed P = 2 m rho g / (2 alpha - eps^2) [1 - exp(-(2 alpha - eps^2) y)]."
  measured: "Exact std from the moment ODE; the printed form overstates it 17x at y = 0.1 and 6x at 0.5, exact once saturated; 20,000-path Monte Carlo lies on the exact curves."
  verdict: "The printed formula is a saturation approximation (docs/janssen.md)."
fig2a:
  claim: "Regular oscillations from the corner mismatch, period set by the characteristic speeds."
  measured: "Period predicted from the saturated state 0.596 (paper wall), 0.623 (Coulomb); measured at dx = 0.01: 0.583, 0.621."
  verdict: "Agrees."
fig2b:
  claim: "Wall stress some 15% larger than centerline; oscillations dissipated by the randomness."
  measured: "wall/center over 5 < y < 10: 1.189 (paper wall), 1.429 (Coulomb)."
  verdict: "Paper wall agrees (19%); Coulomb does not."
fig3:
  claim: "Janssen a good estimate of the centerline; centerline 15-20% below the wall maximum."
  measured: "center/Janssen over 5 < y < 10: 1.53 (paper wall), 1.00-1.02 (Coulomb)."
  verdict: "Only the Coulomb wall gives the Janssen claim, only the paper wall the 15-20%: no single reading gives both."
fig4a:
  claim: "Lower phi: larger fluctuations; at phi = 15 the oscillations reappear."
  measured: "Paper wall, phi 15-30, delta 15, zeta 0.1."
  verdict: "Shown; not quantified."
fig4a_coulomb:
  claim: "As Fig. 4a."
  measured: "phi = 15 with delta = 15 is inadmissible on a Coulomb wall (delta < 13.19 deg there): phi 20-30."
  verdict: "Shown; not quantified."
fig4b:
  claim: "Larger delta: saturation shallower; fluctuations only after saturation."
  measured: "delta 5, 10, 15 on both walls."
  verdict: "Agrees qualitatively."
fig5:
  claim: "Fluctuations about +-4% (delta 15) and +-2.5% (delta 5)."
  measured: "Half range of the normalized centerline deviation over 20 < y < 50 at dy = 0.0007: paper wall 1.27% (delta 15), 0.39% (delta 5); Coulomb 1.60%, 0.44%."
  verdict: "Ordering agrees; amplitudes 3-6x smaller. The node-wise noise has no grid limit (docs/accuracy.md): these numbers describe the grid."
fig5_zeta:
  claim: "A 15-20% variation in the friction coefficient is not unreasonable to reach the ~20% fluctuations of experiments."
  measured: "Paper wall, delta 15: half range 0.61%, 1.27%, 2.65% at zeta = 0.05, 0.1, 0.2 (close to linear in zeta)."
  verdict: "At this dy, 20% fluctuations would need zeta ~ 1.6, far beyond the paper's estimate."
fig6:
  claim: "The wall-only spectrum lies on the both-random one: the fluctuations are due to the wall friction."
  measured: "rms distance in log10 power from the both-random spectrum, k <= 10 cycles/D: internal-only 0.082 (paper wall), 0.026 (Coulomb); wall-only 0.85, 0.68."
  verdict: "Disagrees: here the internal friction carries the fluctuations; the wall-only spectrum lies a decade lower."
fig7:
  claim: "Histogram of the centerline deviation at y = 50 over 10,000 realizations is Gaussian, not exponential."
  measured: "std 1.08%, skewness -0.002, excess kurtosis -0.050, D'Agostino-Pearson p = 0.60."
  verdict: "Agrees: Gaussian."
accuracy:
  claim: "(Beyond the paper) what accuracy costs in time for the deterministic solver."
  measured: "1% centerline error: NT-MC nx 24 in 0.02 s; 0.1%: nx 48 in 0.075 s; L1 orders LxF 0.21, NT 1.36 on the bin problem."
  verdict: "NT is 7-100x LxF in error at equal time (docs/accuracy.md). Drawn from the committed study result."
noise_grid:
  claim: "(Paper) on coarse grids fluctuations are larger; after refinement their size appears to stabilize."
  measured: "Amplitude moves 35-100% over dx = 1/12 ... 1/384, grows like dy at fixed dx and like 1/dx at fixed dy."
  verdict: "Disagrees: the node-wise noise has no grid limit (docs/accuracy.md). Drawn from the committed study result."
field_grid:
  claim: "(Beyond the paper; its open question) friction with a correlation length gives a fluctuation number that is a property of the material, not of the grid."
  measured: "zeta 0.1, ell 0.05-0.25, cfl 0.45, 64 realizations: amplitude 0.046-0.049 (paper wall) and 0.064-0.072 (Coulomb) at dx 1/192, rising by 5-8% per halving of dx (3-7 SE), increments shrinking by 0.6-0.9 per halving; node-wise noise: ~0.009, falling."
  verdict: "Converging: at dx 1/384 the two finest grids agree within 2 SE on the paper wall (all ell) and on the Coulomb wall at ell 0.25; Coulomb ell 0.1 at 1/384-1/768 (1.3 SE); Coulomb ell 0.05 at the edge (2.1 SE at 1/384-1/768). Part of the drift is the deterministic oscillation the coarse grids damp (docs/accuracy.md). Drawn from the committed study results: nx 12-192 for every point, then the finer runs (paper wall to nx 384; Coulomb wall to 384-768, and 1536 at ell 0.05)."
field_beyond:
  claim: "(Paper) the fluctuations are essentially due to the random wall friction; a 15-20% variation in the friction coefficient would explain the 15-20% seen in experiments; the distribution is Gaussian."
  measured: "ell 0.1, zeta 0.1, nx 96: amplitude both 0.0456, internal only 0.0438, wall only 0.0240 (paper wall); peak near ell 0.1-0.2 D; histogram at y 50 (2000 realizations) std 4.2%, skew 0.05, p = 0.16; std 15% needs zeta >= 0.4 at ell = 1 D; std 7.5-10% (a +-20% range) is reached at zeta 0.2-0.3."
  verdict: "Disagrees on the carrier (internal friction, not the wall); agrees on Gaussian; the 15-20% conjecture holds if the experiments quote a +-2 std range, fails if a std (docs/figures.md). Drawn from the committed study result."
loads:
  claim: "(Beyond the paper) EN 1991-4 design pressures of a wheat silo (d = 6 m, h = 24 m) beside the wall pressure with random wall friction."
  measured: "cov 0.2, ell 0.5 m, 4000 realizations: at z = 24 m mean 34.27 kPa, 95% quantile 37.09 kPa, q95/mean 1.082 vs 1 + C_pf = 1.104; P(p_h > p_hf) = 0.004, P(p_h > (1 + C_pf) p_hf) = 0."
  verdict: "The code patch load covers this scatter; it stops covering the 95% quantile from cov 0.31 at ell 2 m, 0.20 at ell 8 m (docs/loads.md)."
sde_accuracy:
  claim: "(Beyond the paper) Euler-Maruyama and Milstein errors and the Monte Carlo error of the stochastic Janssen equation."
  measured: "Strong orders EM 0.58, Milstein 1.05 (multiplicative noise); weak orders 1.04-1.10; MC error ~ N^-0.49."
  verdict: "As theory says (docs/accuracy.md). Drawn from the committed study result."
qmodel_distribution:
  claim: "(The q-model the paper contrasts itself with; Coppersmith et al. 1996) For uniform q the mean-field law P(v) = 4 v exp(-2 v) (N = 2): variance 1/2, an exponential tail."
  measured: "L = 256, periodic, 1,000 realizations: Var v = 0.326 at D = 32 layers, 0.407 at 128, 0.452 at 512, 0.478 at 2048 (SE 0.001-0.002); 1/2 - Var falls by about 0.7 per doubling of D (about D^-0.5). Tail rate above v = 2: 2.75 at D = 32 to 1.76 at 2048, against 1.67 for the mean-field law itself."
  verdict: "Approaches the mean field from below, slowly; exponential tail at every depth."
qmodel_contrast:
  claim: "Figure 7: the continuum's histogram is Gaussian, not exponential as predicted by the q-model."
  measured: "Gaussian against Gamma (likelihood ratio, centre position, independent realizations): the continuum keeps the Gaussian (node-wise friction, 10,000 realizations: std 0.0108 of the mean, p = 0.93; friction field ell 0.1, 2,000: std 0.043, p = 0.38); the q-model in the same geometry (50 sites, 50 widths, 4,000 realizations) rejects it, p = 9e-287, std 0.69 (docs/qmodel.md)."
  verdict: "The contrast holds, computed: Gaussian continuum, exponential q-model. Matched: the same bin width in sites and depth in widths, not the variance."
short_bin:
  claim: "Mueth et al. (1998): in short bins (aspect 1-1.5, friction 10-15 degrees) forces above the mean decay exponentially; the paper: hydrostatic-like, the walls do not support the pack, random packing one possible explanation."
  measured: "Aspect 1.25, phi 15, delta 10, 2,000 realizations: the continuum's bottom loads spread 0.36% (random friction or node-wise density zeta 0.25) and 1.8% (density field ell 0.1): Gaussian. The q-model with walls (transfer 0.18): std 0.61, tail rate 2.36 +- 0.03 against the empirical law's 1.5."
  verdict: "Only the q-model is exponential; neither matches the empirical law's rate; the continuum, even with random packing, gives percent-level spreads, not the experiment's order-one ones."
round_bins:
  claim: "(Beyond the paper) the equilibrium problem in a round (axisymmetric) bin beside the plane slot; fluctuations and the Eurocode's wall pressure in a round silo."
  measured: "phi 30 / delta 15: the round bin saturates at half the slot's stresses in half the depth (wall shear 1/4, z63 0.49 against 0.98 D, paper wall), Janssen K 1.81 against 1.84; Fig. 5 amplitude on the centreline 2.9-3.8x the slot's (node-wise) and 1.7-3.3x (fields), at mid-radius 0.4-0.8x; wheat silo: the round solution's K 0.33-0.34, below the code's p_hf by up to 9.7 kPa (z 12 m)."
  verdict: "Round bins fluctuate more on the axis and less in the annulus (docs/figures.md, Round bins); the oscillation period is 17-19% shorter than the characteristics' prediction (not analysed further). Drawn from the committed study result."
hopper_charts:
  claim: "(Beyond the paper) Jenike's mass-flow limit of a conical hopper, and how likely funnel flow is when the wall friction is random and the hopper is designed a margin below the limit."
  measured: "theta_c from the existence limit of the radial stress field, 41 x 36 (delta, phi_w) in 4 s on 2 cores; within 0.1 deg of the closed form for delta >= 45 (median 0.03 deg). Mean phi_w 20 deg, std 2 deg: the customary 3 deg margin leaves P(funnel) = 0.14 (delta 40) and 0.10 (delta 50); P(funnel) = 1e-3 needs 8.8 and 7.4 deg."
  verdict: "A 3 deg margin covers a wall friction known to about 1 deg; with the scatter of degrees that wall friction tests show, it does not (docs/hopper.md)."
