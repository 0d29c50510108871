"""Hoppers as engineers design them: Jenike's radial stress field (:mod:`.radial`), the
mass-flow boundary (:mod:`.boundary`), arching and ratholes (:mod:`.arching`), the
probability of the wrong flow when the wall friction is random (:mod:`.reliability`) and the
design of one hopper scene (:mod:`.design`). The derivation is in ``docs/hopper.md``."""
