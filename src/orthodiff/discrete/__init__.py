"""Discrete realisations of the continuous differentiators."""

from .fir import FIRFilter

__all__ = ["FIRFilter"]
