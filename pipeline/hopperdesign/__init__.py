"""``binstress hopper``: a hopper designed by Jenike's method, from a scene (:mod:`.scene`)
to a labelled dataset (:mod:`.design`) and its console table, CSV tables and HTML report
(:mod:`.report`). The physics is :mod:`pipeline.hopper`."""
