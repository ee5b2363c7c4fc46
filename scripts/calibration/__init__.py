"""The calibration driver's parts (scripts/calibrate.py is its command line): spec, runner, search, outputs."""
