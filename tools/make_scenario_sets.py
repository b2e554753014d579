"""Regenerate the shipped train / validation / test scenario sets.

Run from the repository root: ``.venv/bin/python tools/make_scenario_sets.py``.
Every scenario is drawn with a fixed seed, so the files come out identical.

- train (16): 128 x 128, hills (smooth) and diamond-square (rough, roughness
  0.6), one or two spherical threats, seeds 1000..1015;
- validation (4): the same kinds, seeds 2000..2003;
- test (6), held out: other terrain seeds *and kinds* — a 160 x 160
  diamond-square of roughness 0.7, a 96 x 96 one of roughness 0.5, hills on
  a 100 x 100 grid with 80 hills, hills with cylinder (no-fly) threats,
  a rough terrain with three threats — and the real Christmas Island model.

The real-terrain sets (issue 23; :func:`real_sets`), split by place so that
no elevation model is in both: ``real_validation.yaml`` (Maunga Whau,
Auckland, 10 m; Luxembourg, 750 m) for tuning, ``real_test.yaml`` (Olinda,
Brazil, 90 m; Christmas Island, 5 m) held out.  Both missions, both threat
shapes, routes from a few hundred metres to tens of kilometres, ``n_max:
"auto"``; see :data:`REAL_SCENARIOS`.

Beside them, the line-of-sight sets (the paper's second mission, Obj2):
``benchmark_los.yaml``, ``train_los.yaml``, ``validation_los.yaml`` and
``test_los.yaml`` hold every scenario of the set of the same stem as its
line-of-sight variant (:func:`uavpath_env.model.missions.los_variant`): name
``<name>-los``, the paper's line-of-sight weights ``(0.30, 0.10, 0.30, 0.15,
0.10, 0.05)`` and an observer on the ground station at the source, 2 m above
the terrain.  The other sets are left as they are.
"""

from __future__ import annotations

import numpy as np

import uavpath_env as ue
from uavpath_env.model.missions import los_variant
from uavpath_env.model.placement import lift_to_band, place_route_threats, place_threats
from uavpath_env.model.scenario import ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set, read_mapping

#: The sets that get a line-of-sight variant file ``<stem>_los.yaml``.
LOS_SETS = ("benchmark", "train", "validation", "test")


def write_los_sets(root: object) -> None:
    """Write ``<stem>_los.yaml`` beside each of :data:`LOS_SETS` (read from its file)."""
    from pathlib import Path

    root = Path(str(root))
    for stem in LOS_SETS:
        base = load_scenario_set(root / f"{stem}.yaml")
        ScenarioSet([los_variant(s) for s in base], name=f"{stem}_los").to_file(
            root / f"{stem}_los.yaml"
        )


def generated(
    name: str, terrain: ue.Terrain, rng: np.random.Generator, n_threats: int, shape: str = "sphere"
) -> ue.Scenario:
    t = terrain
    lo = rng.uniform(0.05, 0.15, 2) * [t.x_max, t.y_max]
    hi = np.array([t.x_max, t.y_max]) - rng.uniform(0.05, 0.15, 2) * [t.x_max, t.y_max]
    if rng.random() < 0.5:
        lo[1], hi[1] = hi[1], lo[1]
    z = t.height(np.array([lo[0], hi[0]]), np.array([lo[1], hi[1]])) + rng.uniform(5, 40, 2)
    # raised where an endpoint would fail its own sample's 3 x 3 clearance test or lack
    # the flown check's margins (SPEC §4; r = resolution / 8, the resolution a cell)
    r = t.cell_size / 8.0
    z = [lift_to_band(t, 5.0, 40.0, p[0], p[1], zi, r) for p, zi in ((lo, z[0]), (hi, z[1]))]
    s = ue.Scenario(
        terrain=t, source=(lo[0], lo[1], z[0]), destination=(hi[0], hi[1], z[1]), name=name
    )
    return s.with_(threats=place_threats(s, n_threats, rng, shape=shape))


#: The real-terrain scenarios: (set, name, terrain file under ``terrains/``,
#: source and destination as fractions of the extent, clearance band
#: ``(d_min, d_max)`` metres, threat count, threat shape, mission).  The
#: bands follow the ground spacing and relief (a tenth to a half of the
#: relief, never under two cells' worth of the 10 m grid).
REAL_SCENARIOS: tuple[tuple, ...] = (
    (
        "real_validation",
        "mw-crater",
        "maunga_whau.tif",
        (0.08, 0.15),
        (0.92, 0.85),
        (10.0, 50.0),
        2,
        "sphere",
        "shortest_path",
    ),
    (
        "real_validation",
        "mw-flank",
        "maunga_whau.tif",
        (0.15, 0.80),
        (0.60, 0.20),
        (10.0, 50.0),
        1,
        "cylinder",
        "line_of_sight",
    ),
    (
        "real_validation",
        "lux-north-south",
        "luxembourg_utm32n.tif",
        (0.25, 0.05),
        (0.80, 0.95),
        (50.0, 300.0),
        3,
        "cylinder",
        "shortest_path",
    ),
    (
        "real_validation",
        "lux-west",
        "luxembourg_utm32n.tif",
        (0.05, 0.40),
        (0.60, 0.70),
        (50.0, 300.0),
        2,
        "sphere",
        "line_of_sight",
    ),
    (
        "real_validation",
        "lux-short",
        "luxembourg_utm32n.tif",
        (0.45, 0.50),
        (0.62, 0.62),
        (50.0, 300.0),
        1,
        "sphere",
        "shortest_path",
    ),
    (
        "real_test",
        "olinda-across",
        "upstream/olinda_dem_utm25s.tif",
        (0.06, 0.10),
        (0.94, 0.90),
        (30.0, 150.0),
        3,
        "sphere",
        "shortest_path",
    ),
    (
        "real_test",
        "olinda-inland",
        "upstream/olinda_dem_utm25s.tif",
        (0.10, 0.75),
        (0.70, 0.30),
        (30.0, 150.0),
        2,
        "cylinder",
        "line_of_sight",
    ),
    (
        "real_test",
        "olinda-short",
        "upstream/olinda_dem_utm25s.tif",
        (0.40, 0.55),
        (0.55, 0.65),
        (30.0, 150.0),
        1,
        "cylinder",
        "shortest_path",
    ),
)


def real_scenario(
    name: str,
    terrain: ue.Terrain,
    src: tuple[float, float],
    dst: tuple[float, float],
    band: tuple[float, float],
    n_threats: int,
    shape: str,
    mission: str,
    rng: np.random.Generator,
) -> ue.Scenario:
    """One real-terrain scenario (endpoints at mid band, lifted where a margin needs it).

    Threats across the straight route, sized by its length
    (:func:`uavpath_env.model.placement.place_route_threats`).
    """
    t = terrain
    ext = np.array([t.x_max, t.y_max])
    a, b = np.array(src) * ext, np.array(dst) * ext
    d_min, d_max = band
    r = t.cell_size / 8.0
    z = [
        lift_to_band(
            t, d_min, d_max, p[0], p[1], float(t.height(p[0], p[1])) + 0.5 * (d_min + d_max), r
        )
        for p in (a, b)
    ]
    s = ue.Scenario(
        terrain=t,
        source=(a[0], a[1], z[0]),
        destination=(b[0], b[1], z[1]),
        d_min=d_min,
        d_max=d_max,
        n_max="auto",
        name=name,
    )
    threats = place_route_threats(s, n_threats, rng, shape=shape)
    s = s.with_(threats=threats)
    return los_variant(s) if mission == "line_of_sight" else s


def real_sets(root: object) -> None:
    """Write ``real_validation.yaml`` and ``real_test.yaml`` (:data:`REAL_SCENARIOS`)."""
    from pathlib import Path

    root = Path(str(root))
    terrains = root.parent / "terrains"
    out: dict[str, list[ue.Scenario]] = {"real_validation": [], "real_test": []}
    for i, (split, name, file, src, dst, band, k, shape, mission) in enumerate(REAL_SCENARIOS):
        t = ue.Terrain.load(terrains / file)
        rng = np.random.default_rng(4000 + i)
        out[split].append(real_scenario(name, t, src, dst, band, k, shape, mission, rng))
    out["real_test"].append(ue.Scenario.from_file(root / "christmas.yaml").with_(n_max="auto"))
    for split, items in out.items():
        ScenarioSet(items, name=split).to_file(root / f"{split}.yaml")


def main() -> None:
    root = ue.DATA_DIR / "scenarios"
    for split, base, count in (("train", 1000, 16), ("validation", 2000, 4)):
        items = []
        for i in range(count):
            rng = np.random.default_rng(base + i)
            kind = "smooth" if i % 2 == 0 else "rough"
            items.append(
                ue.random_scenario(
                    rng, kind=kind, n_threats=1 + i % 2, name=f"{split}-{i:02d}-{kind}"
                )
            )
        ScenarioSet(items, name=split).to_file(root / f"{split}.yaml")
    rng = np.random.default_rng(3000)
    test = [
        generated("test-ds160-r0.7", ue.Terrain.diamond_square(160, 0.7, 60.0, seed=3001), rng, 1),
        generated("test-ds96-r0.5", ue.Terrain.diamond_square(96, 0.5, 60.0, seed=3002), rng, 2),
        generated("test-hills100", ue.Terrain.hills(100, 80, 60.0, seed=3003), rng, 1),
        generated(
            "test-hills-cyl", ue.Terrain.hills(128, 30, 80.0, seed=3004), rng, 2, shape="cylinder"
        ),
        generated("test-ds128-3thr", ue.Terrain.diamond_square(128, 0.6, 60.0, seed=3005), rng, 3),
    ]
    christmas = ue.Scenario.from_file(root / "christmas.yaml")
    ScenarioSet(test + [christmas], name="test").to_file(root / "test.yaml")
    write_los_sets(root)
    real_sets(root)
    for split in (
        "train",
        "validation",
        "test",
        *(f"{s}_los" for s in LOS_SETS),
        "real_validation",
        "real_test",
    ):
        data = read_mapping(root / f"{split}.yaml")
        print(split, len(data["scenarios"]), "scenarios")


if __name__ == "__main__":
    main()
