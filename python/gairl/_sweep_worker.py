"""One run of gairl.sweep: the worker process the sweep starts for each run, with the arguments
a `gairl run` worker gets (RunSpec::args in src/gairl/experiment/sweep_config.cc):

    python3 _sweep_worker.py run CONFIG [--set KEY=VALUE]... --jobs T --out DIR [--gairl-only] --resume

It runs the same library call as `gairl run` (run_gairl, through gairl.run), so no gairl
executable is needed; a killed worker leaves its folder for --resume, as `gairl run` does."""

import os
import sys


def _parse(argv):
    if len(argv) < 2 or argv[0] != "run":
        raise SystemExit(f"gairl sweep worker: expected `run CONFIG …`, got {argv!r}")
    args = dict(config=argv[1], overrides=[], jobs=1, out=None, gairl_only=False, resume=False)
    rest = iter(argv[2:])
    for a in rest:
        if a in ("--set", "--jobs", "--out"):
            value = next(rest, None)
            if value is None:
                raise SystemExit(f"gairl sweep worker: {a} needs a value")
            if a == "--set":
                args["overrides"].append(value)
            elif a == "--jobs":
                args["jobs"] = int(value)
            else:
                args["out"] = value
        elif a in ("--gairl-only", "--resume"):
            args[a[2:].replace("-", "_")] = True
        else:
            raise SystemExit(f"gairl sweep worker: unknown argument {a!r}")
    if args["out"] is None:
        raise SystemExit("gairl sweep worker: --out DIR is required")
    return args


def main(argv):
    args = _parse(argv)
    # The package's folder is this file's: importable however the sweep's Python found it.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from gairl import _gairl

    summary = _gairl.run(args["config"], args["overrides"], args["out"], args["jobs"], True,
                         None, resume=args["resume"], gairl_only=args["gairl_only"])
    print(f"run folder {summary['run_dir']}: finished")


if __name__ == "__main__":
    main(sys.argv[1:])
