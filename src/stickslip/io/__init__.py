"""Files: atomic writes, CSV/JSON/NetCDF text, and result records with unit-suffixed keys."""
