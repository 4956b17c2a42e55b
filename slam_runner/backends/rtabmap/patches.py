"""The changes mogaslam's build makes to RTAB-Map 0.23.8's source: each one small, exact and explained, applied
after extraction (`apply`, from each file's pristine text), recorded in the install's stamp (`patches_sha256`)
so that an install built without them is rebuilt (make recompiles what they touch).

1. **FLANN's kd-trees shuffled from `rand()`**, as the FLANN of RTAB-Map 0.19 (the thesis's) shuffled them,
   instead of from `std::random_device`: with them, two runs of the same input build the same trees, so the
   vocabulary can use RTAB-Map's default kd-tree search (`Kp/NNStrategy 1`) and stay reproducible; the bridge
   seeds `rand()` at every INIT. Without this mogaslam used exact brute-force matching, whose cost per frame grows
   with the dictionary: a run's cost grew with the square of its length.
2. **TORO's edges in a fixed order**: its pose graph kept edges in a map keyed by their addresses, and its
   iterations update edges of one tree level in that order, so the same graph optimised to slightly different
   poses from run to run (heap addresses differ with threads and with what a process allocated before): every
   run with a loop closure could come out different. Keyed by their vertices' ids instead (one edge per pair;
   the order survives TORO reverting an edge).
3. **The close pause only as long as it has to be, if the caller says so**
   (`MOGASLAM_RTABMAP_CLOSE_PAUSE_FROM_INIT=1`): closing a database that changed, `Memory::clear` sleeps 1.5 s
   before writing the session's closing `Info` row, so that its `time_enter` (`DATETIME('NOW')`: whole seconds)
   differs from that of the row written at the session's start — two rows in one second make the next reader
   fail ("another row available"). With the variable it sleeps until the wall clock's second has turned since
   this process last wrote an `Info` row (at most 1 s, none if the session already spans a second boundary);
   without it, the upstream 1.5 s. mogaslam's reprocess of a room took 1.2–1.4 s and then slept 1.5 s.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

CLOSE_PAUSE_FROM_INIT = "MOGASLAM_RTABMAP_CLOSE_PAUSE_FROM_INIT"


class PatchFailed(RuntimeError):
    """The source does not read as the patch expects (another version, or edited by hand)."""


@dataclass(frozen=True)
class Patch:
    path: str  # relative to the source's root
    old: str
    new: str


_SEEDED = "std::mt19937 g(std::rand());  // mogaslam: seeded from rand(), as FLANN 1.8 (RTAB-Map 0.19)"
PATCHES = (
    Patch(
        "corelib/src/rtflann/util/random.h",
        "        std::random_device rd;\n        std::mt19937 g(rd());\n",
        f"        {_SEEDED}\n",
    ),
    Patch(
        "corelib/src/rtflann/algorithms/kdtree_index.h",
        "            std::random_device rd;\n            std::mt19937 g(rd());\n",
        f"            {_SEEDED}\n",
    ),
    Patch(
        "corelib/src/rtflann/util/lsh_table.h",
        "    std::random_device rd;\n    std::mt19937 g(rd());\n",
        f"    {_SEEDED}\n",
    ),
    Patch(
        "corelib/src/optimizer/toro3d/posegraph.h",
        "  typedef typename std::map< Edge*, Edge* > EdgeMap;\n",
        """  /** mogaslam: edges ordered by their vertices' ids, not by their addresses **/
  struct EdgeOrder {
    bool operator()(const Edge* a, const Edge* b) const {
      const int a1 = std::min(a->v1->id, a->v2->id), a2 = std::max(a->v1->id, a->v2->id);
      const int b1 = std::min(b->v1->id, b->v2->id), b2 = std::max(b->v1->id, b->v2->id);
      return a1 < b1 || (a1 == b1 && a2 < b2);
    }
  };
  typedef typename std::map< Edge*, Edge*, EdgeOrder > EdgeMap;
""",
    ),
    Patch(
        "corelib/src/Memory.cpp",
        "namespace rtabmap {\n",
        """#include <chrono>
#include <ctime>
namespace {
// mogaslam: the wall-clock second in which this process last wrote an Info row (the close pause only has to
// outlast it: time_enter is DATETIME('NOW'), whole seconds)
std::time_t mogaslamLastInfoRowSecond = std::time(nullptr);
}

namespace rtabmap {
""",
    ),
    Patch(
        "corelib/src/Memory.cpp",
        "\t\t\t_dbDriver->addInfoAfterRun(0, 0, 0, 0, 0, parameters);\n",
        "\t\t\t_dbDriver->addInfoAfterRun(0, 0, 0, 0, 0, parameters);\n"
        "\t\t\tmogaslamLastInfoRowSecond = std::time(nullptr);  // mogaslam\n",
    ),
    Patch(
        "corelib/src/Memory.cpp",
        "\t\tuSleep(1500);\n",
        f"""\t\tif(!getenv("{CLOSE_PAUSE_FROM_INIT}")) uSleep(1500);
\t\telse {{  // mogaslam: until the second of the last Info row is over (and 20 ms more)
\t\t\tconst auto turned = std::chrono::system_clock::from_time_t(mogaslamLastInfoRowSecond + 1);
\t\t\tconst auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
\t\t\t\tturned - std::chrono::system_clock::now());
\t\t\tif(left.count() > -20) uSleep(int(left.count()) + 20);
\t\t}}
""",
    ),
)


def patches_sha256() -> str:
    return hashlib.sha256(json.dumps([asdict(p) for p in PATCHES]).encode()).hexdigest()


def apply(source: Path) -> list[str]:
    """Patch the source tree at `source` (each file from its pristine text, kept beside it as FILE.orig the first
    time, so that a tree patched by an earlier version of these patches is patched anew); answers the files
    changed, none if every one already reads as patched."""
    changed = []
    for path in dict.fromkeys(p.path for p in PATCHES):
        file = source / path
        pristine = file.with_name(file.name + ".orig")
        original = pristine.read_text() if pristine.is_file() else file.read_text()
        text = original
        for patch in (p for p in PATCHES if p.path == path):
            found = text.count(patch.old)
            if found != 1:
                raise PatchFailed(f"{path}: expected the text to patch exactly once, found it {found}×")
            text = text.replace(patch.old, patch.new)
        if file.read_text() != text:
            if not pristine.is_file():
                pristine.write_text(original)
            file.write_text(text)
            changed.append(path)
    return changed
