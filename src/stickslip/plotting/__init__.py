"""Figures (matplotlib, Agg): run series, mode shapes, maps and risk; computing stays elsewhere."""
