"""The sweep engine: planning, local or Dask execution, the case store, one case's table row
(moving forces on the modal fast path), and the table files.
"""
