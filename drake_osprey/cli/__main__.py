"""python -m drake_osprey.cli"""

import sys

from drake_osprey.cli import main

sys.exit(main())
