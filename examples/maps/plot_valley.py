"""Draw a fire spreading on the example valley: ``results/maps/valley_fire.png`` (``_windy.png``: with its wind
field).

    python examples/maps/plot_valley.py [--seed 0] [--windy] [--out FILE]

The fire is the world's own (``Fire.sample`` from the seed's fire stream, as ``wfmon simulate seed=S
hydra.searchpath=[file://examples/maps/conf] fire=valley`` flies it), stepped without aircraft: the aircraft
never change the fire. Panels at 0, 60, 120 and 180 s after the aircraft would start, and the fuel map.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import Patch

from wfmon.task.render import FIRE_STATES, NO_FUEL_STATE, TERRAIN_CMAP, bare_cells, fire_state_image
from wfmon.seeding import Stream, rng_for
from wfmon.sim.fire import Fire, FireParams

HERE = Path(__file__).resolve().parent


def valley_params(windy: bool = False) -> FireParams:
    """The fire of ``examples/maps/conf/fire/valley.yaml`` (``windy``: ``valley_windy.yaml``)."""
    if windy:
        return FireParams(size=120, width=160, fuel_min=1, fuel_max=20, fuel_map=str(HERE / "valley.npy"),
                          wind_max=0.5, wind_field=str(HERE / "valley_wind.npy"))
    return FireParams(size=120, width=160, fuel_min=1, fuel_max=20, fuel_map=str(HERE / "valley.npy"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--windy", action="store_true", help="with the up-valley wind field (valley_windy.yaml)")
    parser.add_argument("--out", type=Path, default=None, help="default: results/maps/valley_fire[_windy].png")
    args = parser.parse_args()
    args.out = args.out or Path(f"results/maps/valley_fire{'_windy' if args.windy else ''}.png")
    params = valley_params(args.windy)
    rng = rng_for(args.seed, Stream.FIRE)
    fire = Fire.sample(params, rng)
    times = [0.0, 60.0, 120.0, 180.0]
    snapshots, t = [], 0.0
    for target in times:
        while t < target - 1e-9 and not fire.near_edge()[0]:
            fire.step(rng)
            t += params.step_s
        snapshots.append((t, fire_state_image(fire.burning[0], fire.fuel[0], bare_cells(fire)),
                          int(fire.burning[0].sum())))
    x_m, y_m = params.extent_m
    extent = (0, x_m, 0, y_m)
    fig = Figure(figsize=(16, 4.6), layout="constrained")
    axes = fig.subplots(1, len(times) + 1)
    im = axes[0].imshow(params.initial_fuel(), cmap="YlGn", vmin=0, vmax=params.fuel_max, origin="lower",
                        extent=extent, interpolation="nearest")
    axes[0].set_title("Fuel map (fire steps of burning)", fontsize=9)
    fig.colorbar(im, ax=axes[0], shrink=0.7)
    for ax, (when, grid, burning) in zip(axes[1:], snapshots, strict=True):
        ax.imshow(grid, cmap=TERRAIN_CMAP, vmin=0, vmax=3, origin="lower", extent=extent, interpolation="nearest")
        ax.set_title(f"t = {when:.0f} s: {burning} cells burning", fontsize=9)
    for ax in axes:
        ax.set_xlabel("East (m)", fontsize=8)
        ax.set_ylabel("North (m)", fontsize=8)
        ax.tick_params(labelsize=7)
    wind = fire.wind[0]
    fig.suptitle(f"A fire on the example valley (examples/maps/valley.npy, 120 x 160 cells of {params.cell_m:g} m), "
                 f"seed {args.seed}, drawn wind ({wind[0]:+.2f}, {wind[1]:+.2f})"
                 + (" plus the up-valley wind field (up to +0.5 east)" if args.windy else "")
                 + "; river, road and outcrop do not burn",
                 fontsize=10)
    states = [NO_FUEL_STATE, *FIRE_STATES]  # the key: bare ground first, then the fire's states
    colours = [TERRAIN_CMAP.colors[3], *TERRAIN_CMAP.colors[:3]]
    fig.legend(handles=[Patch(facecolor=c, edgecolor="0.3", label=s) for s, c in zip(states, colours, strict=True)],
               loc="outside lower center", ncol=4, fontsize=8)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
