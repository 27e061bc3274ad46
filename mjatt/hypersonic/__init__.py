"""The winged-cone hypersonic vehicle of paper 004 (NASA Langley generic winged-cone, Keshmiri–Colgren–
Mirmirani hypersonic aerodynamic database): aerodynamics, frames and sign conventions
(:mod:`mjatt.hypersonic.aero`, pure numpy — the controllers import it) and the per-run MuJoCo passive
callback that applies them (:mod:`mjatt.hypersonic.callback`, imports mujoco).

Nothing here is imported eagerly: ``import mjatt.hypersonic.aero`` never pulls in mujoco.
"""
