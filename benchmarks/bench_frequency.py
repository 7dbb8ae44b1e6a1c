"""Frequency-domain benchmarks: FRF against python-control, ride metrics against the time domain.

Run: ``.venv/bin/python benchmarks/bench_frequency.py`` (about a minute). Prints Markdown.
The ride metrics are timed cold (a new, equal model each call) and warm (the same model again,
whose pole-residue form and ride channels ridelab keeps), against two time-domain estimates of
the same figures to 2 %: ridelab's own ``simulate`` and ``scipy.signal.lsim``.
"""

from __future__ import annotations

import dataclasses
import time

import control
import numpy as np
from threadpoolctl import threadpool_limits

import ridelab
from ridelab import Body, Corner, Vehicle
from ridelab.standards import iso_2631_1
from ridelab.standards.iso_8608 import class_spectrum

HALF = Vehicle(
    "half-car",
    Body(mass=1500.0, pitch_inertia=2500.0),
    front=Corner(
        distance_to_cg=1.2, spring_rate=30e3, damping=2000.0, unsprung_mass=45.0, tire_rate=200e3
    ),
    rear=Corner(
        distance_to_cg=1.5, spring_rate=28e3, damping=2200.0, unsprung_mass=40.0, tire_rate=200e3
    ),
)
FULL = Vehicle(
    "full-car",
    Body(mass=1500.0, pitch_inertia=2500.0, roll_inertia=600.0),
    front=Corner(
        distance_to_cg=1.2,
        spring_rate=30e3,
        damping=2000.0,
        unsprung_mass=45.0,
        tire_rate=200e3,
        track_width=1.5,
        anti_roll_rate=1e4,
    ),
    rear=Corner(
        distance_to_cg=1.5,
        spring_rate=28e3,
        damping=2200.0,
        unsprung_mass=40.0,
        tire_rate=200e3,
        track_width=1.5,
    ),
)


def median_time(function, repeats: int) -> float:
    function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def frf_benchmark() -> list[str]:
    model = ridelab.build_model(FULL)
    omega = 2 * np.pi * np.geomspace(0.05, 100.0, 10_000)
    system = ridelab.displacement_input_form(model)
    sys = control.ss(system.A, system.B, system.Cy, system.Dy)
    ours = ridelab.frequency_response(model, omega).fresp  # (p, m, K)
    peer = control.frequency_response(sys, omega)
    H = peer.magnitude * np.exp(1j * peer.phase)  # (p, m, K), python-control's order too
    H = H + 1j * omega[None, None, :] * system.Ey[:, :, None]
    scale = np.max(np.abs(ours), axis=(1, 2), keepdims=True)
    difference = float(np.max(np.abs(ours - H) / np.maximum(scale, 1e-300)))
    t_ours = median_time(lambda: ridelab.frequency_response(model, omega), 7)
    t_peer = median_time(lambda: control.frequency_response(sys, omega), 3)
    ratio = t_peer / t_ours
    met = "yes" if ratio >= 10 and difference <= 1e-10 else "**no**"
    return [
        f"| FRF, full car (14 states, {len(system.outputs)} outputs x 4 inputs), 1e4 frequencies "
        f"| {t_ours * 1e3:.1f} ms | control.frequency_response {t_peer * 1e3:.0f} ms "
        f"| {ratio:.1f}x "
        f"| {difference:.1e} | >= 10x, <= 1e-10 | {met} |"
    ]


def ride_benchmark() -> list[str]:
    import scipy.signal

    model = ridelab.build_model(HALF)
    spectrum, speed = class_spectrum("C"), 20.0
    metrics = ridelab.ride_metrics(model, spectrum, speed)
    # warm: the same model again (its pole-residue form and ride channels are kept per model);
    # cold: a new, equal model each call (dataclasses.replace, made outside the timing)
    t_warm = median_time(lambda: ridelab.ride_metrics(model, spectrum, speed), 300)
    copies = iter([dataclasses.replace(model) for _ in range(301)])
    t_cold = median_time(lambda: ridelab.ride_metrics(next(copies), spectrum, speed), 300)

    # the time-domain estimate of the same figures to 2 %: a long simulated ISO road
    road = ridelab.IsoRoad(spectrum, seed=3, dx=0.01)
    outputs = ["body.bounce_acceleration", "front.suspension_deflection", "front.tire_force"]
    expected = np.array(
        [
            metrics.body_acceleration_rms,
            metrics.weighted_acceleration_rms,
            metrics.suspension_travel_rms["front"],
        ]
    )

    def figures(t: np.ndarray, y: np.ndarray) -> np.ndarray:
        """RMS of the acceleration, its Wk-weighted value and the front travel, settled."""
        weighted = iso_2631_1.weighted_acceleration(y[0], 1000.0, "Wk")
        settled = t > 5.0
        return np.sqrt(np.mean(np.stack([y[0], weighted, y[1]])[:, settled] ** 2, axis=1))

    def with_simulate(duration: float) -> np.ndarray:
        t = ridelab.time_grid(duration, 1e-3)
        result = ridelab.simulate(
            model, t, ridelab.wheel_inputs(model, road, speed, t), outputs=outputs
        )
        return figures(t, result.outputs)

    def with_lsim(duration: float) -> np.ndarray:
        # what one would write by hand: scipy's lsim (linear interpolation of the input, as
        # ridelab's first-order hold) on the same displacement-input realisation
        t = ridelab.time_grid(duration, 1e-3)
        inputs = ridelab.wheel_inputs(model, road, speed, t)
        system = ridelab.displacement_input_form(model, outputs)
        _, y, _ = scipy.signal.lsim(
            (system.A, system.B, system.Cy, system.Dy), inputs.elevation.T, t, interp=True
        )
        return figures(t, y.T)

    rows = []
    for name, estimate, repeats in (
        ("ridelab.simulate", with_simulate, 5),
        ("scipy.signal.lsim", with_lsim, 1),
    ):
        duration = 20.0  # doubled until the estimate is within 2 % of the frequency domain
        agreement = np.max(np.abs(estimate(duration) / expected - 1))
        while agreement > 0.02 and duration < 640.0:
            duration *= 2
            agreement = np.max(np.abs(estimate(duration) / expected - 1))
        t_td = median_time(lambda estimate=estimate, duration=duration: estimate(duration), repeats)
        cold, warm = t_td / t_cold, t_td / t_warm
        met = "yes" if t_cold <= 5e-3 and cold >= 100 else "**no**"
        rows.append(
            f"| ride metrics, half car, ISO class C at 20 m/s (frequency domain), vs {name} "
            f"| {t_cold * 1e3:.2f} ms cold / {t_warm * 1e3:.2f} ms warm "
            f"| {name} to 2 % ({duration:g} s simulated + Wk filter) {t_td * 1e3:.0f} ms "
            f"| {cold:.0f}x cold / {warm:.0f}x warm | {agreement:.1%} "
            f"| <= 5 ms, >= 100x | {met} |"
        )
    return [*rows, quadrature_row(model, spectrum, speed)]


def quadrature_row(model, spectrum, speed: float) -> str:
    """Accuracy of the ride-metrics quadrature against a dense trapezoidal reference."""
    from ridelab.analysis._ride import road_response

    corners = ("front", "rear")
    outputs = [
        "body.bounce_acceleration",
        *(f"{c}.suspension_deflection" for c in corners),
        *(f"{c}.tire_force" for c in corners),
    ]
    quadrature = road_response(model, spectrum, speed, outputs)
    f = np.geomspace(spectrum.n_min * speed, spectrum.n_max * speed, 400_001)
    dense = road_response(model, spectrum, speed, outputs, frequency_hz=f)
    psd = np.vstack([dense.psd, dense.psd[0] * iso_2631_1.weighting_magnitude("Wk", f) ** 2])
    u, g = np.log(f), psd * f
    fine, coarse = np.trapezoid(g, u, axis=-1), np.trapezoid(g[:, ::2], u[::2], axis=-1)
    reference = np.sqrt((4 * fine - coarse) / 3)  # Richardson: trapezoids to ~1e-12
    weight = iso_2631_1.weighting_magnitude("Wk", quadrature.frequency_hz)
    ours = np.append(quadrature.rms(), quadrature.rms(weight)[0])
    difference = float(np.max(np.abs(ours / reference - 1)))
    return (
        f"| ride-metrics quadrature, half car (7 RMS figures) "
        f"| {quadrature.frequency_hz.size} nodes | trapezoids on {f.size:.0e} points, Richardson "
        f"| | {difference:.1e} | far below 2 % | {'yes' if difference <= 1e-6 else '**no**'} |"
    )


def main() -> None:
    with threadpool_limits(1, user_api="blas"):
        rows = frf_benchmark() + ride_benchmark()
    print("| benchmark | ridelab | peer | speed-up | difference | target | met |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        print(row)


if __name__ == "__main__":
    main()
