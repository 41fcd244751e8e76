"""Print pip constraints pinning every declared dependency to its lowest allowed version.

Reads pyproject.toml (the dependencies and the ``test`` and ``montecarlo`` extras) and turns
each ``name>=X`` into ``name==X``, so ``make test-lowest`` installs exactly the lower bounds
the package claims to work with.
"""

import re
import sys
import tomllib
from pathlib import Path

EXTRAS = ("test", "montecarlo")


def main() -> int:
    project = tomllib.loads(Path("pyproject.toml").read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in EXTRAS:
        requirements += project["optional-dependencies"][extra]
    for req in requirements:
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)(\[[^]]*\])?\s*>=\s*([^,;\s]+).*", req)
        if m is None:
            print(f"no lower bound in requirement {req!r}", file=sys.stderr)
            return 1
        print(f"{m.group(1)}=={m.group(3)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
