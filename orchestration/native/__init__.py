"""The compiled exchange step of the master (exchange.c), loaded with ctypes: docs/performance.md, "The native
step"."""
