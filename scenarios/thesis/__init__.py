"""The thesis's studies (§2.3, §2.4, §4, §5.1, §5.2) through the sweep engine, its frequency tables,
and the report of our numbers beside the thesis's.
"""
