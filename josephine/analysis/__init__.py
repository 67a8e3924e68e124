"""Comparison of results with reference data: dam-break wall pressure and surge front."""
