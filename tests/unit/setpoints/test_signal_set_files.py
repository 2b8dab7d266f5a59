"""Signal-set files as text: every malformation is one line naming file, key and allowed range."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from hydrotest_setpoints import SignalSetFileError, load_signal_set, signal_set_path

STANDARD = Path(signal_set_path('standard')).read_text()
BURST = re.escape("signals[0] ('xyz_bursts').components[0]")
FIRST_BURST = ('{dof: x, type: sine_burst, frequency_hz: 12.0, cycles: 6, taper_cycles: 2,\n'
               '         amplitude_g: 1.0, delay: 0.1}')

# case: ((text in standard.yaml, replacement), message after 'FILE: ')
MALFORMED = {
    'unclosed flow mapping': ((FIRST_BURST, FIRST_BURST[:-1]),
                              r"not valid YAML: line 38, column 9: expected ',' or '\}', but got "
                              r"'\{' \(while parsing a flow mapping at line 36\)"),
    'tab indentation': (('  - name: heave_burst', '\t- name: heave_burst'),
                        r"not valid YAML: line \d+, column 1: found character '\\t'"),
    'repeated top-level key': (('amplitude_scale: 1.0', 'amplitude_scale: 1.0\ndefault: x'),
                               r"not valid YAML: line 23, column 1: repeated key 'default'"),
    'repeated component key': (('frequency_hz: 12.0,', 'frequency_hz: 12.0, frequency_hz: 13.0,'),
                               r"not valid YAML: line 36, column 56: repeated key 'frequency_hz'"),
    'NaN frequency': (('frequency_hz: 12.0', 'frequency_hz: .nan'),
                      BURST + r'\.frequency_hz = nan: out of range; allowed: \(0, 1000\] Hz'),
    'infinite delay': (('amplitude_g: 1.0, delay: 0.1}', 'amplitude_g: 1.0, delay: .inf}'),
                       BURST + r'\.delay = inf: out of range; allowed: \[0, inf\) s'),
    'NaN amplitude': (('amplitude_g: 1.0, delay: 0.1}', 'amplitude_g: .nan, delay: 0.1}'),
                      BURST + r'\.amplitude_g = nan: out of range; allowed: nonzero, in '
                              r'\(-inf, inf\) g'),
    'NaN envelope': (('displacement_mm: 5.0', 'displacement_mm: .nan'),
                     r'envelope\.translation\.displacement_mm = nan: out of range; allowed: '
                     r'\(0, inf\) mm'),
    'NaN amplitude scale': (('amplitude_scale: 1.0', 'amplitude_scale: .nan'),
                            r'amplitude_scale = nan: out of range; allowed: \(0, 100\]'),
    'amplitude scale out of range': (('amplitude_scale: 1.0', 'amplitude_scale: 1.0e3'),
                                     r'amplitude_scale = 1000: out of range; allowed: \(0, 100\]'),
    'boolean frequency': (('frequency_hz: 12.0', 'frequency_hz: true'),
                          BURST + r'\.frequency_hz: must be a number, got True'),
    'null frequency': (('frequency_hz: 12.0', 'frequency_hz: null'),
                       BURST + r'\.frequency_hz: must be a number, got None'),
    'quoted number': (('frequency_hz: 12.0', 'frequency_hz: "12.0"'),
                      BURST + r"\.frequency_hz: must be a number, got '12.0'"),
    'unit suffix unknown': (('frequency_hz: 12.0', 'frequency_khz: 0.012'),
                            BURST + r": missing 'frequency'; give one of \['frequency_hz'\], "
                                    r"not \['frequency_khz'\]$"),
    'two units for one quantity': (('amplitude_g: 1.0, delay: 0.1}',
                                    'amplitude_g: 1.0, amplitude_m_s2: 9.8, delay: 0.1}'),
                                   BURST + r": give only one of \['amplitude_m_s2', "
                                           r"'amplitude_g'\]"),
    'rotation unit on a translation': (('amplitude_g: 1.0, delay: 0.1}',
                                        'amplitude_deg: 1.0, delay: 0.1}'),
                                       BURST + r": missing 'amplitude'; give one of "
                                               r"\['amplitude', 'amplitude_mm', 'amplitude_m_s2', "
                                               r"'amplitude_g'\], not \['amplitude_deg'\]$"),
    'unknown envelope quantity': (('displacement_mm: 5.0', 'stroke_mm: 5.0'),
                                  r"envelope\.translation: unknown key\(s\) \['stroke_mm'\]"),
    'unknown top-level key': (('default: xyz_bursts', 'default: xyz_bursts\nrig: nominal_l8'),
                              r"unknown key\(s\) \['rig'\]; allowed: \['amplitude_scale', "),
    'cycles off the half-cycle grid': (('cycles: 6,', 'cycles: 6.2,'),
                                       BURST + r'\.cycles = 6\.2: out of range; allowed: multiples '
                                               r'of 0\.5 in \[0\.5, 1000\]'),
    'negative taper': (('taper_cycles: 2,', 'taper_cycles: -2,'), BURST + r'\.taper_cycles = -2: '
                                                                         r'out of range'),
    'frequency above the range': (('frequency_hz: 12.0', 'frequency_hz: 2.0e3'),
                                  BURST + r'\.frequency_hz = 2000: out of range; allowed: '
                                          r'\(0, 1000\] Hz'),
    'unknown DOF': (('{dof: x, type: sine_burst', '{dof: roll, type: sine_burst'),
                    BURST + r"\.dof: must be one of \['x', 'y', 'z', 'phi', 'theta', 'psi'\], got "
                            r"'roll'"),
    'signals not a list': (('signals:\n', 'signals: xyz_bursts\nold_signals:\n'),
                           r"unknown key\(s\) \['old_signals'\]"),
    'default not a signal': (('default: xyz_bursts', 'default: xyz_burst'),
                             r"default 'xyz_burst' is not a signal; signals: \['xyz_bursts', "),
}


@pytest.mark.parametrize('case', list(MALFORMED))
def test_malformed_signal_set_names_file_key_and_range(tmp_path, case):
    (old, new), message = MALFORMED[case]
    assert old in STANDARD
    path = tmp_path / 'set.yaml'
    path.write_text(STANDARD.replace(old, new, 1))
    with pytest.raises(SignalSetFileError) as info:
        load_signal_set(path)
    assert re.match(re.escape(str(path)) + ': ' + message, str(info.value)), str(info.value)
    assert '\n' not in str(info.value)


def test_exponents_without_a_decimal_point_are_numbers(tmp_path):
    """YAML 1.1 (plain PyYAML) reads 12e0 and 1.2e1 as strings; the loader reads numbers."""
    path = tmp_path / 'set.yaml'
    path.write_text(STANDARD.replace('frequency_hz: 12.0', 'frequency_hz: 12e0', 1)
                    .replace('frequency_hz: 16.0', 'frequency_hz: 1.6e1', 1))
    signal = load_signal_set(path).signal('xyz_bursts')
    assert [c.waveform.frequency_hz for c in signal.components[:2]] == [12.0, 16.0]
