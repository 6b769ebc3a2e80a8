"""python -m drake_osprey.cli"""

from drake_osprey.cli import run

run()
