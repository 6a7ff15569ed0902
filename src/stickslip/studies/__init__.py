"""Studies over many runs: parameters, sweeps and maps, Monte Carlo risk, resumable chunk stores,
local-process and Dask backends, model comparison.
"""
