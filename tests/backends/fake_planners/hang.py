"""Starts a child that would outlive it, writes the child's pid to argv[3], then hangs."""

import subprocess
import sys
import time
from pathlib import Path

child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
Path(sys.argv[3]).write_text(str(child.pid))
time.sleep(120)
