"""Write the small real-format fixture files in tests/data/raw/ (run once; the files are kept).

    python tests/io/make_raw_fixtures.py

Every record is 20 Hz and short, so the files stay small. Each good record holds the steady
values of ``TRUTH`` (no noise, so readers can be checked exactly); the broken ones are made from
good ones by one deliberate fault each.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RAW = HERE.parent / "data" / "raw"
sys.path.insert(0, str(HERE))

from _rawgen import Truth, time_series, write_csv  # noqa: E402

KGF = 9.80665
# steady values of the fixtures: U [m/s], drift at the pivot [deg], forces [N], [N m]
TRUTH = Truth(U=1.0, beta_deg=6.0, X=-2.0, Y=9.0, N=3.0, fs=20.0, t_rest=4.0, t_acc=2.0,
              t_steady=16.0, t_stop=2.0, noise=0.02, phi=0.5, speed_noise=0.0005, seed=3)
NOISE = 0.02                # [N], [N m] white noise on the balance channels

BALANCE_X = 0.25            # balance reference point and arm pivot [m] (example TDMS profile)
ARM_RADIUS = 10.0           # [m]


def balance_series(t: Truth) -> dict[str, np.ndarray]:
    """The same run as a Y/N balance at x = 0.25 m with y to port, Mz in N mm, SI units."""
    s = time_series(t)
    speed = s["Vcarr"] / 1e3
    load = (np.clip(speed, 0, None) / t.U) ** 2
    rng = np.random.default_rng(t.seed + 1)
    e = rng.normal(0.0, NOISE, (3, speed.size))
    n_p = t.N - BALANCE_X * t.Y            # N about the balance point
    return {"Carriage Speed": speed, "Drift Angle": np.deg2rad(s["Drift"]),
            "Fx": t.X * load + 0.5 + e[0], "Fy": -t.Y * load - 1.0 + e[1],
            "Mz": (-n_p * load + e[2]) * 1e3 + 200.0, "Prop": np.full(speed.size, 600.0)}


def write_tdms(path: Path, series: dict[str, np.ndarray], props: dict[str, object],
               dt: float) -> None:
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    units = {"Carriage Speed": "m/s", "Drift Angle": "rad", "Fx": "N", "Fy": "N", "Mz": "N mm",
             "Prop": "rpm"}
    objects = [RootObject(properties={"Run": props["Run"], "Test": props["Test"]}),
               GroupObject("Measurement", properties={"Arm Radius": ARM_RADIUS})]
    for name, values in series.items():
        objects.append(ChannelObject("Measurement", name, np.asarray(values, dtype=float),
                                     properties={"unit_string": units[name],
                                                 "wf_increment": dt, "wf_start_offset": 0.0}))
    with TdmsWriter(path) as writer:
        writer.write_segment(objects)


def write_mat73(path: Path, channels: dict[str, np.ndarray], units: dict[str, str],
                header: dict[str, float]) -> None:
    """A MATLAB v7.3 file as MATLAB writes one: HDF5 with a 512-byte text header."""
    import h5py

    def text(group: h5py.Group, key: str, value: str) -> None:
        d = group.create_dataset(key, data=np.array([[ord(c)] for c in value], dtype=np.uint16))
        d.attrs["MATLAB_class"] = np.bytes_("char")

    with h5py.File(path, "w", userblock_size=512) as fh:
        rec = fh.create_group("rec")
        rec.attrs["MATLAB_class"] = np.bytes_("struct")
        for key, values in channels.items():
            d = rec.create_dataset(key, data=np.asarray(values, dtype=float)[None, :])
            d.attrs["MATLAB_class"] = np.bytes_("double")
        u = fh.create_group("units")
        u.attrs["MATLAB_class"] = np.bytes_("struct")
        for key, value in units.items():
            text(u, key, value)
        h = fh.create_group("header")
        h.attrs["MATLAB_class"] = np.bytes_("struct")
        for key, value in header.items():
            d = h.create_dataset(key, data=np.array([[value]]))
            d.attrs["MATLAB_class"] = np.bytes_("double")
    head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created by: captive tests HDF5 schema 1.00 ."
    with path.open("r+b") as fh:
        fh.write(head.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")


def write_matrix_mat73(path: Path, matrix: np.ndarray, names: list[str],
                       units: list[str]) -> None:
    """A v7.3 file with a matrix and two cell arrays of strings (HDF5 object references)."""
    import h5py

    with h5py.File(path, "w", userblock_size=512) as fh:
        d = fh.create_dataset("data", data=matrix.T)            # MATLAB stores transposed
        d.attrs["MATLAB_class"] = np.bytes_("double")
        refs = fh.create_group("#refs#")
        for var, strings in (("names", names), ("units", units)):
            cells = []
            for i, text in enumerate(strings):
                c = refs.create_dataset(f"{var}{i}", data=np.array([[ord(ch)] for ch in text],
                                                                    dtype=np.uint16))
                c.attrs["MATLAB_class"] = np.bytes_("char")
                cells.append(c.ref)
            r = fh.create_dataset(var, data=np.array([cells], dtype=h5py.ref_dtype))
            r.attrs["MATLAB_class"] = np.bytes_("cell")
    head = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created by: captive tests HDF5 schema 1.00 ."
    with path.open("r+b") as fh:
        fh.write(head.ljust(116) + b"\x00" * 8 + b"\x00\x02IM")


def main() -> None:
    import openpyxl
    import scipy.io

    RAW.mkdir(parents=True, exist_ok=True)
    t = TRUTH
    s = time_series(t)
    ott = write_csv(RAW / "ott_small.csv", t, run="7", test="OTT")
    lines = ott.read_text().splitlines()

    # broken CSVs: one fault each
    bad = list(lines)
    bad[4] = "s;mm/s;deg;m;kgf;furlongs;kgf"
    (RAW / "bad_units.csv").write_text("\n".join(bad) + "\n")
    bad = [ln.replace(";FyA", ";FyAft") if i == 3 else ln for i, ln in enumerate(lines)]
    (RAW / "missing_channel.csv").write_text("\n".join(bad) + "\n")
    bad = list(lines)
    cells = bad[5 + 100].split(";")
    cells[0] = "4.5"                        # sample 100 at t = 5.0 s goes back to 4.5 s
    bad[5 + 100] = ";".join(cells)
    (RAW / "time_backwards.csv").write_text("\n".join(bad) + "\n")
    bad = list(lines)
    cells = bad[5 + 200].split(";")
    cells[5] = "1,234"
    bad[5 + 200] = ";".join(cells)
    (RAW / "bad_number.csv").write_text("\n".join(bad) + "\n")
    bad = lines[:5] + [";".join(["0.0"] * 7).replace("0.0", f"{i / 20:.2f}", 1)
                       for i in range(200)]
    (RAW / "never_moves.csv").write_text("\n".join(bad) + "\n")

    # the same run in captive's own layout, comma separated, "name [unit]" headers, N and N mm
    names = ["time [s]", "speed [m/s]", "drift_angle [deg]", "surge [N]", "sway [kgf]",
             "yaw_moment [N mm]"]
    speed = s["Vcarr"] / 1e3
    load = (np.clip(speed, 0, None) / t.U) ** 2
    e = np.random.default_rng(t.seed + 2).normal(0.0, NOISE, (3, speed.size))
    cols = [s["Time"], speed, s["Drift"], t.X * load + e[0], (t.Y * load + e[1]) / KGF,
            (t.N * load + e[2]) * 1e3]
    text = ["# captive layout, made by tests/io/make_raw_fixtures.py", ",".join(names)]
    text += [",".join(f"{v:.6g}" for v in row) for row in np.column_stack(cols)]
    (RAW / "captive_layout.csv").write_text("\n".join(text) + "\n")

    # Excel: a title block, then the header on row 4 and units on row 5, sheet "Run"
    book = openpyxl.Workbook()
    book.active.title = "Notes"
    book["Notes"]["A1"] = "the data are on sheet Run"
    ws = book.create_sheet("Run")
    ws.append(["run", 7])
    ws.append(["test", "OTT"])
    ws.append([])
    ws.append(["Time", "Vcarr", "Drift", "Rarm", "Fx", "FyF", "FyA"])
    ws.append(["s", "mm/s", "deg", "m", "kgf", "kgf", "kgf"])
    for row in np.column_stack([s[k] for k in ("Time", "Vcarr", "Drift", "Rarm", "Fx", "FyF",
                                               "FyA")]):
        ws.append([round(float(v), 6) for v in row])
    book.save(RAW / "ott_small.xlsx")
    ws["C30"] = "n/a"
    book.save(RAW / "bad_cell.xlsx")

    # TDMS: a RAT run on a balance, with zero files before and after
    rat = Truth(**{**t.__dict__, "radius": ARM_RADIUS})
    series = balance_series(rat)
    dt = 1.0 / t.fs
    write_tdms(RAW / "rat_balance.tdms", series, {"Run": 31, "Test": "RAT"}, dt)
    n0 = 40
    zero = {k: v[:n0] for k, v in series.items()}      # at rest: the first 2 s
    write_tdms(RAW / "rat_balance_zero.tdms", zero, {"Run": 31, "Test": "zero"}, dt)
    post = {k: (v + 0.05 if k in ("Fx", "Fy") else v) for k, v in zero.items()}
    write_tdms(RAW / "rat_balance_post.tdms", post, {"Run": 31, "Test": "zero"}, dt)
    data = (RAW / "rat_balance.tdms").read_bytes()
    (RAW / "truncated.tdms").write_bytes(data[: len(data) - 500])

    # MATLAB: v5 (scipy) and v7.3 (HDF5), channels in struct "rec", units in struct "units"
    channels = {k: s[k] for k in ("Time", "Vcarr", "Drift", "Fx", "FyF", "FyA")}
    units = {"Time": "s", "Vcarr": "mm/s", "Drift": "deg", "Fx": "kgf", "FyF": "kgf",
             "FyA": "kgf"}
    scipy.io.savemat(RAW / "ott_v5.mat", {"rec": channels, "units": units,
                                          "header": {"run": 7.0}}, do_compression=True)
    write_mat73(RAW / "ott_v73.mat", channels, units, {"run": 7.0})
    # MATLAB: one matrix, a column a channel, names and units in cell arrays
    names = list(channels)
    matrix = np.column_stack([channels[k] for k in names])
    unit_list = [units[k] for k in names]
    scipy.io.savemat(RAW / "ott_matrix_v5.mat", {
        "data": matrix, "names": np.array(names, dtype=object),
        "units": np.array(unit_list, dtype=object), "run": 7.0})
    write_matrix_mat73(RAW / "ott_matrix_v73.mat", matrix, names, unit_list)
    (RAW / "not_a_mat.mat").write_bytes(b"MATLAB 5.0 MAT-file, but then nothing useful" * 3)


if __name__ == "__main__":
    main()
