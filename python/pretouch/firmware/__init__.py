"""Firmware co-simulation driver: see :mod:`pretouch.firmware.cosim` (not imported
here, so ``python -m pretouch.firmware.cosim`` runs without a runpy warning)."""
