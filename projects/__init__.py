"""OpenMMLab-style projects namespace; MapRF lives in ``projects.maprf``."""
