"""beltdrive: belt-drive dynamics with ANCF belt and LCP contact."""
__version__ = "0.1.0"
