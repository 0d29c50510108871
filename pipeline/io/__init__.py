"""Where a run's blocks go: the sinks (:mod:`.sinks`: the protocol and how one is picked),
the NetCDF file (:mod:`.netcdf`), the shard folder (:mod:`.shards`) and the Zarr store
(:mod:`.zarrstore`)."""
