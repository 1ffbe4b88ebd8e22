"""Print the commands of the README's first fenced sh block, one per line."""

import re
import sys

text = open(sys.argv[1], encoding="utf-8").read()
block = re.search(r"```sh\n(.*?)```", text, re.S)
if block is None:
    sys.exit("README has no fenced sh block")
command = ""
for line in block.group(1).splitlines():
    line = line.strip()
    if not line or line.startswith("#"):
        continue
    if line.endswith("\\"):
        command += line[:-1] + " "
        continue
    print(command + line)
    command = ""
