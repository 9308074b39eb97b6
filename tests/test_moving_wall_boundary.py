"""A moving wall (boundaries/moving_wall.py): a wall group in prescribed rigid translation
with its planes."""
import numpy as np
import pytest

from mpsimplicit import Model, Simulation, cases, read
from mpsimplicit.boundaries.moving_wall import MovingWall
from mpsimplicit.cases import hydrostatic, poiseuille
from mpsimplicit.cases.poiseuille import analytic
from mpsimplicit.options import Options
from mpsimplicit.parameters import ConfigError
from mpsimplicit.particles import FLUID

U, GAP = 2e-3, 1e-3


def _with_wall(case, wall_of, velocity, planes, **overrides):
    """Case ``case``'s model with a moving wall: the wall and dummy particles for which
    ``wall_of(state)`` is True, the planes ``planes``."""
    config = cases.configure(case.NAME, overrides)
    setup = case.build(config)
    s = setup.state
    ids = s.id[(s.kind != FLUID) & wall_of(s)]
    setup.boundaries.conditions.append(MovingWall(ids, velocity, planes))
    return Model(s, setup.boundaries, Options.from_validated(config),
                 velocity_scale=setup.velocity_scale), config, ids


def _lid(**overrides):
    """The periodic channel whose upper plate (plane 1) slides along x."""
    return _with_wall(poiseuille, lambda s: s.x[:, 1] > GAP / 2, overrides.pop("velocity"),
                      [1], l0=GAP / 20, body_force=[0.0, 0.0], **overrides)


def test_wall_moves_by_the_integral_of_its_velocity():
    """``U(t) = (a t, 0)``: after the steps the group and its plane have moved by ``a t^2 /
    2`` (the midpoint rule is exact for a linear velocity) and carry ``U(t)``; the fluid
    and the other plate stay where the flow puts them."""
    a = 0.05
    model, _, ids = _lid(velocity=lambda t: (a * t, 0.0))
    s = model.state
    start = {i: x for i, x in zip(s.id.tolist(), s.x[:, 1].tolist())}
    x0 = s.x[np.isin(s.id, ids), 0].copy()
    t = 0.0
    for _ in range(20):
        dt = model.time_step()
        model.step(dt)
        t += dt
    s = model.state
    moving = np.isin(s.id, ids)
    order = np.argsort(s.id[moving])
    period = model.period[0]
    shift = np.mod(s.x[moving][order, 0] - x0 + 0.5 * period, period) - 0.5 * period
    np.testing.assert_allclose(shift, 0.5 * a * t**2, rtol=1e-9)
    assert np.all(s.x[moving, 1] == [start[i] for i in s.id[moving]])   # no normal motion
    np.testing.assert_allclose(s.u[moving], [[a * t, 0.0]] * int(moving.sum()), rtol=1e-12)
    np.testing.assert_allclose(model.walls.velocity[1], [a * t, 0.0], rtol=1e-12)
    assert np.all(model.walls.velocity[0] == 0.0)


def test_sliding_lid_drives_startup_couette_flow(tmp_path):
    """The upper plate's particles move at U along x (wrapping round the period): the
    x-velocity against the start-up Couette series at every frame, within the
    sliding-plane case's threshold (0.05 transient, L/20; tests/test_moving_walls.py)."""
    model, config, _ = _lid(velocity=(U, 0.0), t_end=0.1, output_interval=0.02)
    Simulation(model, 0.1, 0.02, path=tmp_path / "c.h5", case="poiseuille",
               config=config).run()
    res = read(tmp_path / "c.h5")
    errs = []
    for fr in list(res)[1:]:
        f = fr.kind == FLUID
        ref = analytic(fr.x[f, 1], fr.time, 0.0, 1e-6, GAP, U=U)
        errs.append(np.sqrt(np.sum((fr.u[f, 0] - ref) ** 2) / np.sum(ref**2)))
    assert len(errs) == 5 and max(errs) < 0.05, errs


def test_piston_pushes_the_fluid_ahead_of_it():
    """A tank's left wall (plane 0, normal +x) moves into the water at 0.2 m/s: it moves
    0.2 t, no fluid particle gets behind it, the water next to it is pushed along, and
    the time step keeps the wall's Courant number under cfl."""
    speed = 0.2
    model, config, ids = _with_wall(hydrostatic, lambda s: (s.x[:, 0] < 0) & (s.x[:, 1] > 0),
                                    (speed, 0.0),
                                    [0], l0=0.02)
    assert model.time_step() <= config["cfl"] * model.l0 / speed + 1e-15
    t = 0.0
    while t < 0.1:
        dt = model.time_step()
        model.step(dt)
        t += dt
    s = model.state
    f = s.kind == FLUID
    assert model.walls.point[0, 0] == pytest.approx(speed * t, rel=1e-9)
    assert s.x[f, 0].min() >= speed * t
    near = f & (s.x[:, 0] < speed * t + 2 * model.l0) & (s.x[:, 1] < 0.2)
    assert near.any() and s.u[near, 0].mean() > 0.5 * speed


def test_moving_wall_restart_is_bitwise_identical(tmp_path):
    """A run with a moving wall, stopped at half time and restarted (the wall's planes
    from the checkpoint), ends bit for bit where the run in one go does."""
    def build():
        return _lid(velocity=lambda t: (U * min(1.0, 50 * t), 0.0), t_end=0.02,
                    output_interval=0.01)

    model, config, _ = build()
    Simulation(model, 0.02, 0.01, path=tmp_path / "A" / "r.h5", case="poiseuille",
               config=config).run()
    model, config, _ = build()
    config = {**config, "t_end": 0.01}
    Simulation(model, 0.01, 0.01, path=tmp_path / "B" / "r.h5", case="poiseuille",
               config=config).run()
    fresh, _, _ = build()
    Simulation.restart(tmp_path / "B" / "r.checkpoint.h5", model=fresh, t_end=0.02).run()
    fa, fb = read(tmp_path / "A" / "r.h5")[-1], read(tmp_path / "B" / "r.h5")[-1]
    assert fa.time == fb.time
    for k in ("x", "u", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k))


def test_bad_moving_walls_are_refused():
    config = cases.configure("poiseuille", {"l0": GAP / 10})
    for ids, words in (([10**9], "particle ids"), (None, "wall or dummy")):
        setup = poiseuille.build(config)
        s = setup.state
        ids = s.id[s.kind == FLUID][:3] if ids is None else ids
        setup.boundaries.conditions.append(MovingWall(ids, (U, 0.0)))
        with pytest.raises(ConfigError, match=words):
            Model(s, setup.boundaries, Options.from_validated(config))
    with pytest.raises(ConfigError, match="planes"):
        _with_wall(poiseuille, lambda s: s.x[:, 1] > GAP / 2, (U, 0.0), [7], l0=GAP / 10)
    with pytest.raises(ConfigError, match="components"):
        _with_wall(poiseuille, lambda s: s.x[:, 1] > GAP / 2, (U, 0.0, 0.0), [1],
                   l0=GAP / 10)
