#!/usr/bin/python3
"""Writes a random-walk particle run as EnSight Gold (C binary, little-endian), for benchmarks of
store size and conversion speed. It is an independent writer: numpy only, nothing from Granary,
so that Granary's reader is tested on bytes it did not produce.

What the run models
-------------------
N spheres in a box 0.4 x 0.2 x 0.2 m whose corner sits at (0.05, 0.05, 0.05) m, so that no
coordinate is centred on 0 (float32 then keeps ~7 digits of a 0.05..0.45 m value, as in real
runs). Each particle follows an Ornstein-Uhlenbeck (Langevin) walk, integrated in float64 with K
substeps of h = dt/K per frame:

    v <- v * exp(-h/tau) + sigma_v * sqrt(1 - exp(-2h/tau)) * xi     (xi ~ N(0,1) per component)
    x <- x + v * h

This is the exact OU update for v, so the velocity stays stationary, N(0, sigma_v^2) per
component, for any h. Particle centres reflect at the walls, kept one radius away (the velocity
component normal to the wall flips). Radii are lognormal around 1 mm (median 1 mm, log-sd 0.2)
and fixed per particle. Frame 0 is the initial state (uniform positions, stationary velocities);
frame k is at t = k * dt. Every frame the particles are written in a new random order, as
parallel solvers write them; the ids (1..N) follow the particles.

Files written (NAME defaults to random_walk, ***** is the zero-padded frame number)
-----------------------------------------------------------------------------------
NAME.case           FORMAT / GEOMETRY (model: static box, measured: 1 per frame) / VARIABLE /
                    TIME (one time set, start 0, increment 1)
NAME.geo            static model geometry, part 1 "box": the 8 corners and 6 quad4 walls
                    (a model geometry is required by VTK's legacy readers)
NAME.*****.mgeo     measured geometry:
                      "C Binary" 80 | description 80 | "particle coordinates" 80 |
                      np int32 | ids int32[np] | xyz float32[3 np], interleaved x1 y1 z1 x2 ...
NAME.*****.radius   scalar per measured node: description 80 | float32[np]
NAME.*****.velocity vector per measured node: description 80 | float32[3 np], interleaved

80-byte strings are NUL-padded; all numbers little-endian. Per particle and frame that is
4 (id) + 12 (xyz) + 4 (radius) + 12 (velocity) = 32 bytes.

Usage: random_walk_ensight.py --out DIR [--particles N] [--steps S] [--dt DT] [--substeps K]
                              [--tau TAU] [--sigma-v SV] [--seed SEED] [--name NAME]
                              [--force] [--verbose]
"""
import argparse
import os
import sys
import time

try:
    import numpy as np
except ImportError:
    # A `python3` first on PATH (pyenv, a venv) may lack Debian's python3-numpy: run again
    # under the system interpreter (only when run as a program, never on import).
    if __name__ == "__main__" and sys.executable != "/usr/bin/python3" \
            and os.path.exists("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise

BOX_LO = np.array([0.05, 0.05, 0.05])
BOX_HI = BOX_LO + np.array([0.4, 0.2, 0.2])
RADIUS_MEDIAN = 1e-3
RADIUS_LOG_SD = 0.2


# --- EnSight binary records -------------------------------------------------------------------

def ensight_string(text):
    """One 80-byte record, NUL-padded; at most 79 characters so a NUL always ends it."""
    raw = text.encode("ascii")[:79]
    return raw + b"\0" * (80 - len(raw))


def write_measured_geometry(path, description, ids, xyz):
    with open(path, "wb") as f:
        f.write(ensight_string("C Binary"))
        f.write(ensight_string(description))
        f.write(ensight_string("particle coordinates"))
        f.write(np.array([len(ids)], dtype="<i4"))
        f.write(np.ascontiguousarray(ids, dtype="<i4"))
        # Measured coordinates are interleaved per particle, unlike Gold model coordinates.
        f.write(np.ascontiguousarray(xyz, dtype="<f4"))


def write_measured_variable(path, description, values):
    """A scalar (np,) or vector (np, 3) per measured node; vectors interleaved per particle."""
    with open(path, "wb") as f:
        f.write(ensight_string(description))
        f.write(np.ascontiguousarray(values, dtype="<f4"))


def write_box_geometry(path, description):
    """Part 1: the box walls as 6 quad4 over its 8 corners (Gold model: coordinates blocked)."""
    corners = np.array([[BOX_HI[a] if (i >> a) & 1 else BOX_LO[a] for a in range(3)]
                        for i in range(8)])
    # Corner i has bit a set when it sits on the high side of axis a; 1-based connectivity.
    quads = np.array([[1, 3, 7, 5], [2, 6, 8, 4],    # x low, x high
                      [1, 5, 6, 2], [3, 4, 8, 7],    # y low, y high
                      [1, 2, 4, 3], [5, 7, 8, 6]])   # z low, z high
    with open(path, "wb") as f:
        for text in ("C Binary", description, "static box walls",
                     "node id off", "element id off", "part"):
            f.write(ensight_string(text))
        f.write(np.array([1], dtype="<i4"))
        f.write(ensight_string("box"))
        f.write(ensight_string("coordinates"))
        f.write(np.array([len(corners)], dtype="<i4"))
        f.write(np.ascontiguousarray(corners.T, dtype="<f4"))   # x[nn], y[nn], z[nn]
        f.write(ensight_string("quad4"))
        f.write(np.array([len(quads)], dtype="<i4"))
        f.write(np.ascontiguousarray(quads, dtype="<i4"))


def case_text(name, stars, times):
    pattern = name + "." + "*" * stars
    # VTK's legacy case parser reads at most 256 characters a line: a few time values a line.
    values = [" ".join("%.10g" % t for t in times[i:i + 6]) for i in range(0, len(times), 6)]
    return "\n".join([
        "FORMAT", "type: ensight gold", "",
        "GEOMETRY",
        "model: %s.geo" % name,
        "measured: 1 %s.mgeo" % pattern, "",
        "VARIABLE",
        "scalar per measured node: 1 radius %s.radius" % pattern,
        "vector per measured node: 1 velocity %s.velocity" % pattern, "",
        "TIME", "time set: 1", "number of steps: %d" % len(times),
        "filename start number: 0", "filename increment: 1", "time values:",
    ] + values) + "\n"


# --- the walk ---------------------------------------------------------------------------------

def initial_state(rng, particles, sigma_v):
    """Radii, per-particle wall limits for the centres, uniform positions, stationary velocities."""
    radius = RADIUS_MEDIAN * np.exp(RADIUS_LOG_SD * rng.standard_normal(particles))
    lo = BOX_LO + radius[:, None]
    hi = BOX_HI - radius[:, None]
    x = lo + (hi - lo) * rng.random((particles, 3))
    v = sigma_v * rng.standard_normal((particles, 3))
    return radius, lo, hi, x, v


def reflect(x, v, lo, hi):
    """Mirror centres that crossed a wall back inside and flip that velocity component.
    A substep moves a particle far less than the box, so one reflection is enough; the clip
    only guards extreme user parameters."""
    for out, wall in ((x < lo, lo), (x > hi, hi)):
        x[out] = 2.0 * wall[out] - x[out]
        v[out] = -v[out]
    np.clip(x, lo, hi, out=x)


def advance(rng, x, v, lo, hi, dt, substeps, tau, sigma_v, noise):
    """One frame of K exact-OU velocity substeps with explicit position updates, in place."""
    h = dt / substeps
    decay = np.exp(-h / tau)
    kick = sigma_v * np.sqrt(-np.expm1(-2.0 * h / tau))
    for _ in range(substeps):
        rng.standard_normal(out=noise)
        v *= decay
        noise *= kick
        v += noise
        x += v * h
        reflect(x, v, lo, hi)


# --- the run ----------------------------------------------------------------------------------

def step_files(out_dir, name, stars, step):
    stem = os.path.join(out_dir, "%s.%0*d" % (name, stars, step))
    return stem + ".mgeo", stem + ".radius", stem + ".velocity"


def write_frame(out_dir, name, stars, step, t, rng, radius, x, v):
    """Writes frame `step` in a fresh random order; returns its file-order float32 arrays."""
    order = rng.permutation(len(radius))
    frame = {"ids": (order + 1).astype(np.int32),
             "positions": x[order].astype(np.float32),
             "radius": radius[order].astype(np.float32),
             "velocity": v[order].astype(np.float32)}
    mgeo, rad, vel = step_files(out_dir, name, stars, step)
    write_measured_geometry(mgeo, "random walk frame %d t=%.10g s" % (step, t),
                            frame["ids"], frame["positions"])
    write_measured_variable(rad, "radius", frame["radius"])
    write_measured_variable(vel, "velocity", frame["velocity"])
    return frame


def write_run(out_dir, particles=1_000_000, steps=10, dt=0.01, substeps=20, tau=0.02,
              sigma_v=0.1, seed=1, name="random_walk", keep_steps=None):
    """Writes the run into the existing directory `out_dir`.

    Returns a dict: "case" (path), "times" (float64[steps]) and, for each step in keep_steps
    (default: all), the arrays as written, in file order, stacked over the kept steps:
    "steps" (int[k]), "ids" (int32[k, N]), "positions" and "velocity" (float32[k, N, 3]),
    "radius" (float32[k, N]).
    """
    keep = set(range(steps) if keep_steps is None else keep_steps)
    rng = np.random.default_rng(seed)
    stars = max(5, len(str(steps - 1)))
    times = dt * np.arange(steps)
    radius, lo, hi, x, v = initial_state(rng, particles, sigma_v)
    noise = np.empty_like(v)
    kept = []
    for step in range(steps):
        if step > 0:
            advance(rng, x, v, lo, hi, dt, substeps, tau, sigma_v, noise)
        frame = write_frame(out_dir, name, stars, step, times[step], rng, radius, x, v)
        if step in keep:
            kept.append((step, frame))
    write_box_geometry(os.path.join(out_dir, name + ".geo"),
                       "random walk: %d particles, tau %g s, sigma_v %g m/s"
                       % (particles, tau, sigma_v))
    case = os.path.join(out_dir, name + ".case")
    with open(case, "w") as f:
        f.write(case_text(name, stars, times))
    result = {"case": case, "times": times, "steps": np.array([s for s, _ in kept], dtype=int)}
    for key in ("ids", "positions", "radius", "velocity"):
        result[key] = np.stack([frame[key] for _, frame in kept]) if kept else None
    return result


# --- command line -----------------------------------------------------------------------------

def parse_args(argv):
    p = argparse.ArgumentParser(description="Write an Ornstein-Uhlenbeck random-walk particle "
                                "run as EnSight Gold measured data (C binary, little-endian).")
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument("--particles", type=int, default=1_000_000)
    p.add_argument("--steps", type=int, default=10, help="frames written")
    p.add_argument("--dt", type=float, default=0.01, help="frame interval, s")
    p.add_argument("--substeps", type=int, default=20, help="integration substeps per frame")
    p.add_argument("--tau", type=float, default=0.02, help="velocity relaxation time, s")
    p.add_argument("--sigma-v", type=float, default=0.1, help="velocity sd per component, m/s")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--name", default="random_walk", help="case name: DIR/NAME.case")
    p.add_argument("--force", action="store_true", help="write into a non-empty directory")
    p.add_argument("--verbose", action="store_true", help="print a one-line summary")
    args = p.parse_args(argv)
    positive = {"--particles": args.particles, "--steps": args.steps, "--dt": args.dt,
                "--substeps": args.substeps, "--tau": args.tau}
    for flag, value in positive.items():
        if not value > 0:
            p.error("%s must be positive" % flag)
    if args.sigma_v < 0:
        p.error("--sigma-v must not be negative")
    if args.particles > 2**31 - 1:
        p.error("--particles must fit EnSight's int32 ids")
    return args


def prepare_dir(path, force):
    """Creates `path`; an existing non-empty directory is refused unless --force."""
    if os.path.isdir(path) and os.listdir(path) and not force:
        sys.exit("random_walk_ensight: %s exists and is not empty (use --force)" % path)
    os.makedirs(path, exist_ok=True)


def main(argv=None):
    args = parse_args(argv)
    prepare_dir(args.out, args.force)
    start = time.perf_counter()
    run = write_run(args.out, args.particles, args.steps, args.dt, args.substeps, args.tau,
                    args.sigma_v, args.seed, args.name, keep_steps=())
    seconds = time.perf_counter() - start
    if args.verbose:
        size = sum(os.path.getsize(os.path.join(args.out, f)) for f in os.listdir(args.out))
        print("random_walk_ensight: %s, %d particles x %d steps, %.1f MB in %.2f s"
              % (run["case"], args.particles, args.steps, size / 1e6, seconds))


if __name__ == "__main__":
    main()
