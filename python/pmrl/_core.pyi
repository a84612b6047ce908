"""Type stubs for the native module ``pmrl._core`` (kept honest by ``mypy.stubtest``)."""

__version__: str
