"""The sweep engine: planning, local or Dask execution, the case store, one case's table row,
superposition of moving forces, and the table files.
"""
