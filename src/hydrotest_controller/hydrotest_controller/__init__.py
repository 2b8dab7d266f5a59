"""hydrotest_controller: exact-linearization control laws Case I-IV (pure core, no ROS imports).

``ControlLaw(rig, case, gains)`` evaluates u = beta_j^-1 (v - alpha_j) of the
paper's eqs. (6a), (6b), (7a)-(7d); ``law.kernel`` with ``law.params`` is the
same law compiled for an @njit closed loop.
"""
from hydrotest_controller.cases import Case
from hydrotest_controller.errors import CodegenError, GainError, LawInputError
from hydrotest_controller.gains import DEFAULT_BANDWIDTH, Gains
from hydrotest_controller.kernels import bryant_rates_to_body_rates, law_kernel
from hydrotest_controller.laws import ControlLaw, LawOutput

__all__ = ['DEFAULT_BANDWIDTH', 'Case', 'CodegenError', 'ControlLaw', 'GainError',
           'LawInputError', 'LawOutput', 'Gains', 'bryant_rates_to_body_rates', 'law_kernel']
