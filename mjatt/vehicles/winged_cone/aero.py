"""The winged cone's aerodynamics under the vehicle's name: this *is* :mod:`mjatt.winged_cone_aero`.

The model lives in that neutral module because the winged-cone laws' nominal model evaluates the same
polynomials (:mod:`mjatt.controllers.hypersonic`) and the laws do not import the vehicles.  The name is an
alias of the one module object, not a copy: a test that patches ``aero.X`` patches what every user reads.
"""

import sys

from mjatt import winged_cone_aero

sys.modules[__name__] = winged_cone_aero
