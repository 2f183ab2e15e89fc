"""The source paper's study as an application of the generic engine.

The paper evaluates the exemplary hydraulic orthosis (docs/exemplary_concept.md) on a 3x3
grid L_T_mm x D_obj_mm with a static and a dynamic model. This package holds what is the
paper's and not the engine's: its reference numbers, its findings (each checked against a
run), the layout of its Fig 4 and its report texts. Nothing generic imports it; the
command line uses it for the exemplary concept.
"""
from .application import PAPER, PaperStudy, applies_to, findings
from .fig4 import fig4

__all__ = ["PAPER", "PaperStudy", "applies_to", "findings", "fig4"]
