"""The winged cone's reference: paper 004's (α, β, μ) command, α along a quintic ramp
(:class:`mjatt.controllers.hypersonic.AttitudeCommand`)."""

from mjatt.controllers.hypersonic import AttitudeCommand

__all__ = ["REFERENCES"]

#: type → (class, {key: (kind, default)}, required keys)
REFERENCES = {
    "hypersonic_attitude": (AttitudeCommand, {"alpha_start": ("float", 0.10), "alpha_end": ("float", 0.12),
                                              "t_start": ("nonneg", 10.0), "t_ramp": ("pos", 5.0),
                                              "beta": ("float", 0.0), "mu": ("float", 0.0)}, ()),
}
