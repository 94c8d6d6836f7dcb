"""Sub-commands of the ``afbdsc-nlink`` command line, one module each."""
