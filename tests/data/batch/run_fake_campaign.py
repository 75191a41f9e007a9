"""Run a campaign with the fake case function (for the kill-and-resume test): a separate process to kill.

Usage: python run_fake_campaign.py CAMPAIGN.toml OUT_DIR [serial|processes|dask] [WORKERS]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from fake_case import fake_case  # noqa: E402

from ridequal.batch.campaign import load_campaign  # noqa: E402
from ridequal.batch.engine import run_campaign  # noqa: E402
from ridequal.batch.executors import make_executor  # noqa: E402

if __name__ == "__main__":
    kind = sys.argv[3] if len(sys.argv) > 3 else "serial"
    workers = int(sys.argv[4]) if len(sys.argv) > 4 else None
    summary = run_campaign(load_campaign(sys.argv[1]), sys.argv[2], executor=make_executor(kind, workers),
                           case_fn=fake_case, echo=lambda m: print(m, file=sys.stderr, flush=True))
    sys.exit(0 if summary["passed"] else 3)
