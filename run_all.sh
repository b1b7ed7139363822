#!/usr/bin/env bash
# Run the study: every case given (default: cases/*.toml), then write report/.
#   ./run_all.sh                      the default study
#   ./run_all.sh cases/x.toml ...     only these cases (report still covers all of results/)
# Installs what a fresh Debian 12 machine lacks when run as root; otherwise prints the apt-get line.
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=/usr/bin/python3

debian_packages=(yade python3-numpy python3-scipy python3-pandas python3-matplotlib python3-pytest)

ensure_dependencies() {
  local missing=()
  command -v yade >/dev/null 2>&1 || missing+=(yade)
  for module in numpy scipy pandas matplotlib pytest; do
    [ -x "$PYTHON" ] && "$PYTHON" -c "import $module" >/dev/null 2>&1 || missing+=("python3-$module")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -eq 0 ]; then
    echo "installing missing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq "${debian_packages[@]}" >/dev/null
  else
    echo "missing: ${missing[*]}. Run as root:  apt-get install -y ${debian_packages[*]}" >&2
    exit 1
  fi
}

ensure_dependencies

if [ $# -gt 0 ]; then cases=("$@"); else cases=(cases/*.toml); fi

# Validate every case before any simulation starts.
"$PYTHON" -m analysis.cases "${cases[@]}"

total=${#cases[@]}
index=0
for case_file in "${cases[@]}"; do
  index=$((index + 1))
  executable=$("$PYTHON" -m analysis.cases --executable "$case_file")
  echo "== case $index/$total: $case_file ($executable)"
  "$executable" -n -x yade_scripts/run_case.py "$case_file" --progress "case $index/$total" \
    2> >(grep -v -e '^TCP python prompt' -e '^XMLRPC info provider' -e '^Welcome to Yade' -e '^Using python version' -e '^Running script' >&2) \
    | grep -v -e '^TCP python prompt' -e '^XMLRPC info provider' -e '^Welcome to Yade' -e '^Using python version' -e '^Running script'
done

"$PYTHON" -m analysis.report
