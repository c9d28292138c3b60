"""The ``vsi`` command line: `main` dispatches to one module per subcommand (modes, run, sweep, plot,
check, study, report).
"""
