"""The FMUs' sources (the package `mgsta_cosim.fmus.sources`).

pythonfmu slave scripts, one distinct file name per FMU (pythonfmu #228),
their shared glue `vector_slave.py` and the status shim `status_shim.c`;
`native/` holds the C sources of the native FMUs. None of them is imported
by mgsta_cosim: `mgsta_cosim.fmus` stages and packs them into FMUs.
"""
