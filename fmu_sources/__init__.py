"""pythonfmu slave scripts, one distinct file name per FMU (pythonfmu #228).

They are not imported by mgsta_cosim: build_fmus.py stages each with
`vector_slave.py` and a copy of mgsta_cosim.equations (as the package
`mgsta_equations`) and packs them into an FMU.
"""
