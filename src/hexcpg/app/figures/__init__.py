"""Figures (matplotlib, headless)."""
import matplotlib

matplotlib.use("Agg")
