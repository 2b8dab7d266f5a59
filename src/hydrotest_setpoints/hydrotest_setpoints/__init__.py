"""hydrotest_setpoints: C3 test signals with analytic derivatives, and YAML signal sets.

The pure core (no ROS imports): waveforms (tapered sine burst, shock pulse,
sine sweep, band-limited random, CSV playback) placed on DOFs and summed into a
:class:`Composite`, evaluated to a :class:`Reference` or sampled on the control
grid by :func:`sample`; signal sets loaded by :func:`load_signal_set`.
"""
from hydrotest_setpoints.envelope import EnvelopeLimits, EnvelopeReport, envelope_check
from hydrotest_setpoints.errors import (
    ParameterRangeError,
    PlaybackFileError,
    SignalError,
    SignalSetFileError,
)
from hydrotest_setpoints.playback import Playback, load_playback_csv
from hydrotest_setpoints.signal_set import (
    SignalSet,
    load_signal_set,
    signal_set_from_dict,
    signal_set_path,
)
from hydrotest_setpoints.signals import Component, Composite, Reference, sample
from hydrotest_setpoints.units import G0, Amplitude, AmplitudeKind, Dof, Quantity
from hydrotest_setpoints.waveforms import (
    BandLimitedRandom,
    PulseShape,
    ShockPulse,
    SineSweep,
    SweepLaw,
    TaperedSineBurst,
)

__all__ = [
    'G0', 'Amplitude', 'AmplitudeKind', 'BandLimitedRandom', 'Component', 'Composite', 'Dof',
    'EnvelopeLimits', 'EnvelopeReport', 'ParameterRangeError', 'Playback', 'PlaybackFileError',
    'PulseShape', 'Quantity', 'Reference', 'ShockPulse', 'SignalError', 'SignalSet',
    'SignalSetFileError', 'SineSweep', 'SweepLaw', 'TaperedSineBurst', 'envelope_check',
    'load_playback_csv', 'load_signal_set', 'sample', 'signal_set_from_dict', 'signal_set_path',
]
