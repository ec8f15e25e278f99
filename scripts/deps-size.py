#!/usr/bin/env python3
"""What scripts/install-deps.sh SET would download on a fresh Debian 12 machine: the packages of
the set and everything they depend on (apt-cache's recursive Depends/PreDepends), less the
packages of priority required/important/standard that every Debian 12 installation has, summed
from the archive's Size and Installed-Size fields. Prints one JSON line.
    scripts/deps-size.py [all|build]"""
import json
import pathlib
import subprocess
import sys


def closure(packages):
    out = subprocess.run(["apt-cache", "depends", "--recurse", "--no-recommends", "--no-suggests",
                          "--no-conflicts", "--no-breaks", "--no-replaces", "--no-enhances",
                          *packages], capture_output=True, text=True, check=True).stdout
    return sorted({l.strip() for l in out.splitlines()
                   if l.strip() and not l.startswith(" ") and "<" not in l})


def sizes(names):
    out = subprocess.run(["apt-cache", "show", "--no-all-versions", *names],
                         capture_output=True, text=True, check=True).stdout
    n = download = installed = 0
    for record in out.split("\n\n"):
        fields = dict(line.split(":", 1) for line in record.splitlines()
                      if ":" in line and not line.startswith(" "))
        if "Package" not in fields:
            continue
        if fields.get("Priority", "optional").strip() in ("required", "important", "standard"):
            continue
        n += 1
        download += int(fields.get("Size", "0"))
        installed += int(fields.get("Installed-Size", "0")) * 1024
    return n, download, installed


def main():
    which = sys.argv[1] if len(sys.argv) > 1 else "all"
    script = pathlib.Path(__file__).with_name("install-deps.sh")
    listed = subprocess.run([str(script), which, "--list"], capture_output=True, text=True,
                            check=True).stdout.split()
    n, download, installed = sizes(closure(listed))
    print(json.dumps({"set": which, "listed": len(listed), "packages": n,
                      "download_mb": round(download / 1e6, 1),
                      "installed_mb": round(installed / 1e6, 1)}))


if __name__ == "__main__":
    main()
