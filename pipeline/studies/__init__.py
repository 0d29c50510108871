"""Studies: what accuracy costs, what the paper's claims come to, and the docs' tables.

Each module offers ``NAME`` and ``main(argv)``, and is run as ``binstress study NAME``
(the workflow's ``studies`` target calls exactly that). They write NetCDF or JSON under
``data/benchmarks/`` by default, with the code version and the machine recorded.
"""
