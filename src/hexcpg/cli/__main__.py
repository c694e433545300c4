"""``python -m hexcpg.cli``."""
import sys

from . import main

sys.exit(main())
