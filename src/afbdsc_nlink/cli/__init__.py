"""The command line: ``afbdsc-nlink track | reproduce | bench``."""

from .main import main

__all__ = ["main"]
