"""``damperlab synthesize``: a synthetic rig measurement (model run plus sensor noise) of a sine test."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..conventions import Convention
from ..errors import DamperlabError
from ..outputs import TABLE_SUFFIXES
from ..params.damper import default_amplitude
from ..units import parse_quantity
from .common import add_damper_args, add_excitation_args, damper_from_args, emit_json, parse_number, parse_seed

#: most samples one synthetic record may hold (a 600 MB CSV; memory about 1 GB while it is made)
MAX_SAMPLES = 10_000_000
#: the data loggers' formats synthesize writes besides the tables (damperlab.measurements.read_loggers)
LOGGER_FORMATS = {".tdms": "tdms", ".mf4": "mdf"}
#: most cycles of one synthetic record
MAX_CYCLES = 10_000


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("synthesize", help="write a synthetic rig measurement (model + sensor noise) of a sine test",
                       description="Drive the damper model with a sine and write what the TU/e rig would record: "
                                   "t_s, x_m, F_N sampled in the kHz range with white load-cell and LVDT noise and, "
                                   "optionally, the ~5 Hz disturbance of Fig. 5.2. The file says it is synthetic.")
    add_damper_args(p)
    add_excitation_args(p, kinds=("--sine",), trajectory=None, cycles_default="10",
                        cycles_help="number of cycles (default 10)")
    # the defaults of damperlab.measurements.synthetic, taken in run: that module loads scipy, which --help does
    # not (tests/test_cli_startup.py ties the numbers written here to them)
    p.add_argument("--sample-rate", default=None, metavar="HZ", help="rig sample rate (default 2000 Hz)")
    p.add_argument("--force-noise", default=None, metavar="N", help="load-cell white noise RMS (default 8 N)")
    p.add_argument("--position-noise", default=None, metavar="M", help="LVDT white noise RMS (default 2e-05 m)")
    p.add_argument("--disturbance", metavar="N", help="add a 5 Hz force disturbance of this amplitude (Fig. 5.2)")
    p.add_argument("--seed", default="0", metavar="INT", help="noise seed (default 0)")
    p.add_argument("--out", required=True, metavar="RUN.csv",
                   help="measurement file to write: .csv, .xlsx, .mat, .parquet (t_s, x_m, F_N and a JSON sidecar) or "
                        "a data logger's .tdms (LabVIEW waveforms) or .mf4 (ASAM MDF4): group Dyno, channels "
                        "Displacement [mm] and Force [N], the metadata as file properties")
    p.add_argument("--convention", choices=[c.value for c in Convention], default=Convention.THESIS.value,
                   help="sign of the force written: thesis (compression negative, (4.5); default) or dyno (compression "
                        "positive; the file says so in a 'force_positive: compression' line, which damperlab reads)")
    # besides the tables, the files of data loggers (read back by every command that reads a run, issue 25)
    p.set_defaults(func=run, output_formats={"out": {**TABLE_SUFFIXES, **LOGGER_FORMATS}})


def run(args: argparse.Namespace) -> int:
    from ..excitation import Sine
    from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE
    from ..measurements.synthetic import synthesize
    from ..measurements.write_loggers import write_logger_copy

    params = damper_from_args(args)
    f = parse_quantity(args.sine, name="--sine", expected="frequency", default_unit="Hz")
    amp = default_amplitude(params, None if args.amplitude is None else
                            parse_quantity(args.amplitude, name="--amplitude", expected="length", default_unit="m"))
    cycles = parse_number(args.cycles, "--cycles", positive=True, hi=MAX_CYCLES)
    seed = parse_seed(args.seed)
    rate = DEFAULT_SAMPLE_RATE if args.sample_rate is None else \
        parse_quantity(args.sample_rate, name="--sample-rate", expected="frequency", default_unit="Hz")
    if not rate > 0:
        raise DamperlabError(f"--sample-rate {args.sample_rate}: must be > 0 Hz")
    samples = cycles / f * rate if f > 0 else 0.0
    if samples > MAX_SAMPLES:
        raise DamperlabError(f"--sample-rate {rate:g} Hz over {cycles:g} cycles of {f:g} Hz would write {samples:.3g} "
                             f"samples, more than the limit of {MAX_SAMPLES:.0e} (about {MAX_SAMPLES * 60 / 1e9:.1f} GB "
                             "of CSV): lower the rate or the number of cycles")
    dist = None if args.disturbance is None else parse_quantity(args.disturbance, name="--disturbance",
                                                                  expected="force", default_unit="N")
    m = synthesize(params, Sine(f, amp, cycles=cycles),
                   sample_rate=rate,
                   force_noise_N=DEFAULT_FORCE_NOISE_N if args.force_noise is None else
                   parse_quantity(args.force_noise, name="--force-noise", expected="force", default_unit="N"),
                   position_noise_m=DEFAULT_POSITION_NOISE_M if args.position_noise is None else
                   parse_quantity(args.position_noise, name="--position-noise", expected="length", default_unit="m"),
                   disturbance=dist, seed=seed)
    if args.convention == "dyno":
        m = m.replace(F=-m.F, metadata={**m.metadata, "force_positive": "compression"})
    if Path(args.out).suffix.lower() in LOGGER_FORMATS:     # a data logger's file (issue 25)
        write_logger_copy(m, args.out)
    else:
        m.to_csv(args.out)
    emit_json({"output": str(Path(args.out)), "samples": int(m.t.size), "sample_rate_hz": m.sample_rate,
               "duration_s": m.duration, **{k: v for k, v in m.metadata.items()}})
    return 0
