"""What kind of silo a scene is, with the reason for each call (EN 1991-4:2006).

- slenderness by h_c/d_c (1.5, 5.1): slender >= 2, intermediate 1-2, squat 0.4-1, and at or
  below 0.4 a retaining silo if its bottom is flat (5.4; a squat one with a hopper);
- action assessment class (2.5, Table 2.1, as recalled): class 1 below 100 t, class 3 above
  10,000 t, or above 1,000 t with an outlet eccentricity e_o > 0.25 d_c or (squat) a filling
  eccentricity e_f > 0.25 d_c; class 2 otherwise;
- thin or thick wall (1.5): a circular silo with d_c / t > 200 is thin-walled;
- steep or shallow hopper (6.1): steep if tan beta < (1 - K) / (2 mu_h), K and mu_h at their
  lower characteristic values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G = 9.81  # m s-2: kN of weight to tonnes of mass
SLENDER, INTERMEDIATE, RETAINING = 2.0, 1.0, 0.4
LARGE_ECCENTRICITY = 0.25  # e / d_c above which 5.2.4 (large eccentricity) applies


@dataclass(frozen=True)
class Call:
    """One classification: what it is and why."""

    name: str
    value: str
    reason: str
    clause: str


def slenderness(aspect: float) -> str:
    if aspect >= SLENDER:
        return "slender"
    if aspect > INTERMEDIATE:
        return "intermediate"
    return "squat"


def slenderness_call(h_c: float, d_c: float, bottom: str) -> Call:
    a = h_c / d_c
    cls = slenderness(a)
    bounds = {"slender": ">= 2", "intermediate": "between 1 and 2", "squat": "<= 1"}
    reason = f"h_c/d_c = {h_c:g}/{d_c:g} = {a:.4g} {bounds[cls]}"
    if cls == "squat" and a <= RETAINING:
        reason += f"; at or below {RETAINING} but with a hopper, so not a retaining silo"
    if bottom == "flat" and cls == "squat" and a > RETAINING:
        reason += f" and above {RETAINING}"
    return Call("slenderness", cls, reason, "1.5, 5.1")


def required_class(capacity_t: float, e_o_ratio: float, e_f_ratio: float, squat: bool) -> tuple:
    """(the least action class Table 2.1 allows, why)."""
    if capacity_t > 10_000:
        return 3, f"capacity {capacity_t:.4g} t > 10,000 t"
    if capacity_t > 1_000 and e_o_ratio > LARGE_ECCENTRICITY:
        return 3, f"capacity {capacity_t:.4g} t > 1,000 t with e_o/d_c = {e_o_ratio:.3g} > 0.25"
    if capacity_t > 1_000 and squat and e_f_ratio > LARGE_ECCENTRICITY:
        return 3, f"squat, capacity {capacity_t:.4g} t > 1,000 t, e_f/d_c = {e_f_ratio:.3g} > 0.25"
    if capacity_t < 100:
        return 1, f"capacity {capacity_t:.4g} t < 100 t"
    return 2, f"capacity {capacity_t:.4g} t (100 to 10,000 t, no large eccentricity)"


def action_class_call(given: int | None, capacity_t: float, least: int, why: str) -> Call:
    if given is None:
        return Call(
            "action class",
            "2",
            f"silo.action_class not given: class 2 assumed (Table 2.1 would give {least}: {why})",
            "2.5, Table 2.1",
        )
    note = f"given; Table 2.1 gives at least {least} ({why})"
    return Call("action class", str(given), note, "2.5, Table 2.1")


def wall_call(shape: str, d_c: float, t: float | None) -> Call:
    if shape != "circular":
        return Call("wall", "non-circular", f"{shape} silo: no thin/thick rule", "1.5")
    if t is None:
        return Call(
            "wall",
            "thick",
            "silo.wall_thickness_m not given: the thick-wall patch (two squares) is used",
            "1.5, 5.2.1.2",
        )
    r = d_c / t
    thin = r > 200
    return Call(
        "wall",
        "thin" if thin else "thick",
        f"d_c/t = {d_c:g}/{t:g} = {r:.4g} {'>' if thin else '<='} 200",
        "1.5",
    )


def hopper_call(beta: float, k: float, mu_h: float) -> tuple[bool, Call]:
    lim = (1.0 - k) / (2.0 * mu_h)
    tb = math.tan(beta)
    steep = tb < lim
    reason = (
        f"tan beta = {tb:.4g} {'<' if steep else '>='} (1 - K)/(2 mu_h) = "
        f"(1 - {k:.4g})/(2 x {mu_h:.4g}) = {lim:.4g} (K, mu_h lower characteristic)"
    )
    return steep, Call("hopper", "steep" if steep else "shallow", reason, "6.1 (3)")
