"""Envelope-check benchmark: milliseconds to check 20000 reference samples (prints figures).

Run: ``scripts/in_env.sh python bench/bench_envelope.py`` from the workspace root.
For l = 6 and l = 8: :func:`hydrotest_model.envelope.envelope_violations` on the
first 20000 samples (2 s at 10 kHz) of the large set's default signal, and for
comparison the scalar kinematics (actuator_lengths, pose_jacobian) looped over
the same samples. Each figure is the best of several repeats (the machine is shared).
"""
from __future__ import annotations

import time
from collections.abc import Callable

from hydrotest_model import kinematics, load_rig, nominal_rig_path
from hydrotest_model.envelope import envelope_violations
from hydrotest_setpoints import load_signal_set, sample, signal_set_path

N_SAMPLES = 20000
DT = 1e-4
REPEATS = 7


def best_ms(run: Callable[[], object], repeats: int = REPEATS) -> float:
    """Best of ``repeats`` timings of run(), in milliseconds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return min(times) * 1e3


def main() -> None:
    signal = load_signal_set(signal_set_path('large')).signal()
    ref = sample(signal, DT, N_SAMPLES)
    print(f'envelope check of {N_SAMPLES} samples ({signal.name}), best of {REPEATS}:')
    for name in ('nominal_l6', 'nominal_l8'):
        rig = load_rig(nominal_rig_path(name))

        def scalar_loop(rig=rig) -> None:
            for x1, z2 in zip(ref[:, 0], ref[:, 1], strict=True):
                kinematics.actuator_lengths(rig, x1)
                kinematics.pose_jacobian(rig, x1) @ z2

        vectorized = best_ms(lambda rig=rig: envelope_violations(rig, ref))
        looped = best_ms(scalar_loop, repeats=2)
        print(f'  {name}: envelope_violations {vectorized:6.1f} ms '
              f'({vectorized / N_SAMPLES * 1e3:.2f} us/sample, '
              f'{len(envelope_violations(rig, ref))} violations); scalar kinematics loop '
              f'{looped:7.1f} ms ({looped / vectorized:.0f}x)')


if __name__ == '__main__':
    main()
