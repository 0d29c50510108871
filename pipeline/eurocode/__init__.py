"""EN 1991-4:2006 (Eurocode 1, part 4: silos): the characteristic loads of a silo.

One module a part of the code, each of pure functions of scalars and arrays (kPa, m, kN/m):

- :mod:`.ledger`: the record of every formula used, with its clause and its values;
- :mod:`.classify`: action class, slender/intermediate/squat, thin/thick wall, steep/shallow
  hopper, each with its reason;
- :mod:`.walls`: vertical-wall pressures at filling and discharge (5.2, 5.3);
- :mod:`.patch`: patch loads and the uniform-increase alternative (5.2.1.2-5.2.2.4, 5.3.2.3);
- :mod:`.bottoms`: hoppers and flat bottoms (Section 6);
- :mod:`.design`: the load cases of Table 3.1 assembled into one labelled dataset;
- :mod:`.report`: the calculation report (HTML) and the CSV tables.

Clause and equation numbers are those of EN 1991-4:2006 as recalled; the code's text was not
on this machine to check them (docs/loads.md says which formulas were cross-checked against
independent public implementations and where the readings differ).
"""
