#!/usr/bin/env bash
# Deployment tests: the Debian package as shipped. Run by ctest (tests/deploy/CMakeLists.txt):
#   deploy_test.sh package   cpack -G DEB, check control data and contents, unpack to a root
#   deploy_test.sh unit      systemd-analyze verify and security on the packaged unit
#   deploy_test.sh server    the packaged server and client end to end, live backup, SIGTERM,
#                            restore from the backup
#   deploy_test.sh manifests the Dockerfile and the Kubernetes manifest against the package
# Environment (set by CMake): MESOSHOCK_TEST_BUILD_DIR, MESOSHOCK_TEST_SOURCE_DIR,
# MESOSHOCK_TEST_WORK (scratch, shared by the three through the deploy_package fixture),
# MESOSHOCK_TEST_VERSION, MESOSHOCK_TEST_CPACK, MESOSHOCK_TEST_PYTHON.
set -euo pipefail

mode=${1:?usage: deploy_test.sh package|unit|server}
B=${MESOSHOCK_TEST_BUILD_DIR:?}
W=${MESOSHOCK_TEST_WORK:?}
VERSION=${MESOSHOCK_TEST_VERSION:?}
CPACK=${MESOSHOCK_TEST_CPACK:-cpack}
PY=${MESOSHOCK_TEST_PYTHON:-python3}
ROOT=$W/root
UNIT=$ROOT/usr/lib/systemd/system/mesoshock-server.service

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
ok() { echo "ok: $*"; }
# expect_eq WHAT EXPECTED ACTUAL
expect_eq() {
  [ "$2" = "$3" ] || fail "$1: expected '$2', got '$3'"
  ok "$1 = '$3'"
}
# A JSON value by a Python expression on `d`, e.g. json_get FILE 'd["state"]'.
json_get() {
  "$PY" -c 'import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$1" "$2"
}

# The maintainer scripts as dpkg runs them, but with PATH holding only stubs that log their
# arguments: no user, directory or unit of this machine is touched, and a command the stubs do
# not cover fails the script ("not found") instead of running for real.
test_maintainer_scripts() {
  local control=$1 stubs=$W/stubs log=$W/stubs.log c
  mkdir -p "$stubs"
  for c in getent groupadd useradd install chgrp chmod systemctl rm rmdir; do
    cat >"$stubs/$c" <<EOF
#!/bin/sh
echo "$c \$*" >>"$log"
# getent: the user and group exist only when STUB_USER_EXISTS=1.
if [ "$c" = getent ] && [ "\${STUB_USER_EXISTS:-0}" != 1 ]; then exit 2; fi
exit 0
EOF
    chmod +x "$stubs/$c"
  done
  # run_script SCRIPT ARGS...: exit status of the script; its calls in $log.
  run_script() {
    : >"$log"
    local rc=0
    env -i PATH="$stubs" STUB_USER_EXISTS="${STUB_USER_EXISTS:-0}" /bin/sh "$control/$1" "${@:2}" \
      >/dev/null 2>"$W/stubs.err" || rc=$?
    return $rc
  }
  local systemd=0
  [ -d /run/systemd/system ] && systemd=1

  # First install: group, then user, then the state dir (when this machine has none).
  run_script postinst configure || fail "postinst configure failed: $(cat "$W/stubs.err")"
  grep -qx 'groupadd --system mesoshock' "$log" || fail "postinst: no groupadd: $(cat "$log")"
  grep -qx 'useradd --system --gid mesoshock --home-dir /var/lib/mesoshock --no-create-home --shell /usr/sbin/nologin --comment mesoshock job server mesoshock' "$log" ||
    fail "postinst: no system user without login: $(cat "$log")"
  if [ ! -d /var/lib/mesoshock ]; then
    grep -qx 'install -d -m 0750 -o mesoshock -g mesoshock /var/lib/mesoshock' "$log" ||
      fail "postinst: state dir not created 0750 mesoshock: $(cat "$log")"
  fi
  if [ "$systemd" = 0 ]; then
    ! grep -q '^systemctl' "$log" || fail "postinst called systemctl without a running systemd"
  else
    grep -qx 'systemctl daemon-reload' "$log" || fail "postinst: no daemon-reload"
  fi
  # Again (an upgrade from 0.0.9), with the user present: nothing is created twice.
  STUB_USER_EXISTS=1 run_script postinst configure 0.0.9 || fail "postinst (upgrade) failed"
  ! grep -qE '^(groupadd|useradd)' "$log" || fail "postinst re-created the user: $(cat "$log")"
  local rc=0
  run_script postinst bogus || rc=$?
  expect_eq "postinst exit status for an unknown action" 1 "$rc"
  ok "postinst: user, group and state dir once; idempotent on upgrade"

  for c in remove upgrade; do
    run_script prerm "$c" || fail "prerm $c failed"
    if [ "$systemd" = 1 ]; then
      grep -qx 'systemctl stop mesoshock-server.service' "$log" || fail "prerm $c: unit not stopped"
    else
      ! grep -q '^systemctl' "$log" || fail "prerm $c called systemctl without a running systemd"
    fi
  done
  ok "prerm stops the unit when systemd runs"
  run_script postrm purge || fail "postrm purge failed: $(cat "$W/stubs.err")"
  grep -qx 'rm -f /etc/systemd/system/multi-user.target.wants/mesoshock-server.service' "$log" ||
    fail "postrm purge leaves the enablement link"
  grep -qx 'rmdir /etc/mesoshock' "$log" || fail "postrm purge leaves /etc/mesoshock"
  # The data is never deleted with rm -r, only an empty directory with rmdir.
  ! grep -qE '^rm .*-r|^rm .*/var/lib' "$log" || fail "postrm deletes data: $(cat "$log")"
  run_script postrm remove || fail "postrm remove failed"
  ok "postrm: purge forgets the unit, keeps the data"
}

# ---------------------------------------------------------------------------------------------
# package: build the .deb from this build tree and unpack it.
test_package() {
  rm -rf "$W"
  mkdir -p "$W/pkg"
  echo "cpack -G DEB (builds whatever is out of date first) ..."
  if ! (cd "$B" && "$CPACK" -G DEB --config "$B/CPackConfig.cmake" -B "$W/pkg") >"$W/cpack.log" 2>&1; then
    tail -n 40 "$W/cpack.log" >&2
    fail "cpack -G DEB failed (log: $W/cpack.log)"
  fi
  local arch deb
  arch=$(dpkg --print-architecture)
  shopt -s nullglob
  local debs=("$W"/pkg/*.deb)
  shopt -u nullglob
  # One package, named as Debian names them: name_version-release_arch.deb.
  expect_eq "packages built" 1 "${#debs[@]}"
  deb=${debs[0]}
  expect_eq "package file" "mesoshock_${VERSION}-1_${arch}.deb" "$(basename "$deb")"

  # Control fields.
  expect_eq Package mesoshock "$(dpkg-deb -f "$deb" Package)"
  expect_eq Version "${VERSION}-1" "$(dpkg-deb -f "$deb" Version)"
  expect_eq Architecture "$arch" "$(dpkg-deb -f "$deb" Architecture)"
  expect_eq Maintainer "mesoshock maintainers" "$(dpkg-deb -f "$deb" Maintainer)"
  expect_eq Recommends sqlite3 "$(dpkg-deb -f "$deb" Recommends)"
  # Depends must name the runtime library packages the binaries are linked to (found by
  # dpkg-shlibdeps, or the fallback list): without them an installed server would not start.
  # passwd: postinst runs useradd. libcairo2 and fonts-dejavu-core: the figures.
  local depends lib
  depends=$(dpkg-deb -f "$deb" Depends)
  echo "Depends: $depends"
  for lib in 'libgrpc\+\+1\.51' libprotobuf32 libsqlite3-0 libhdf5-103-1 libcairo2 libgomp1 \
    libc6 libstdc\\+\\+6 passwd fonts-dejavu-core; do
    [[ ", $depends," =~ ,\ ${lib}[\ ,] ]] || fail "Depends lacks ${lib//\\/}: $depends"
  done
  ok "Depends names the runtime libraries"

  # Contents: every file where the unit, the docs and the FHS expect it, nothing else.
  dpkg-deb -c "$deb" | awk '{print $1, $6}' >"$W/contents.txt"
  local entry
  for entry in \
    "-rwxr-xr-x ./usr/sbin/mesoshock-server" \
    "-rwxr-xr-x ./usr/bin/mesoshock" \
    "-rwxr-xr-x ./usr/sbin/mesoshock-backup" \
    "-rwxr-xr-x ./usr/libexec/mesoshock/mesoshock-healthcheck" \
    "-rw-r--r-- ./usr/lib/systemd/system/mesoshock-server.service" \
    "-rw-r--r-- ./etc/mesoshock/server.conf" \
    "-rw-r--r-- ./usr/share/man/man1/mesoshock.1.gz" \
    "-rw-r--r-- ./usr/share/man/man8/mesoshock-server.8.gz" \
    "-rw-r--r-- ./usr/share/man/man8/mesoshock-backup.8.gz" \
    "-rw-r--r-- ./usr/share/bash-completion/completions/mesoshock" \
    "-rw-r--r-- ./usr/share/zsh/vendor-completions/_mesoshock" \
    "-rw-r--r-- ./usr/share/doc/mesoshock/deploy.md"; do
    grep -qxF -- "$entry" "$W/contents.txt" || fail "package lacks '$entry' (contents: $W/contents.txt)"
  done
  ok "package holds the binaries, unit, config, man pages, scripts and docs"
  local stray
  stray=$(awk '{print $2}' "$W/contents.txt" | grep -vE '^\./(etc/mesoshock|usr)(/|$)|^\./(etc/)?$' || true)
  [ -z "$stray" ] || fail "files outside /usr and /etc/mesoshock: $stray"
  ! grep -q '^[^ ]* \./usr/local' "$W/contents.txt" || fail "files under /usr/local"
  ok "no file outside /usr and /etc/mesoshock"

  # Maintainer scripts and conffiles.
  dpkg-deb -e "$deb" "$W/control"
  expect_eq conffiles "/etc/mesoshock/server.conf" "$(cat "$W/control/conffiles")"
  local s
  for s in postinst prerm postrm; do
    [ -x "$W/control/$s" ] || fail "$s is missing or not executable"
    sh -n "$W/control/$s" || fail "$s: syntax error"
  done
  grep -q 'useradd --system' "$W/control/postinst" || fail "postinst creates no system user"
  grep -q '/var/lib/mesoshock' "$W/control/postinst" || fail "postinst creates no state dir"
  grep -q 'systemctl stop' "$W/control/prerm" || fail "prerm does not stop the unit"
  if command -v shellcheck >/dev/null; then
    shellcheck -s sh "$W/control/postinst" "$W/control/prerm" "$W/control/postrm"
    ok "shellcheck of the maintainer scripts"
  else
    echo "note: shellcheck not installed, maintainer scripts only syntax-checked"
  fi
  ok "maintainer scripts present, executable, valid sh"
  test_maintainer_scripts "$W/control"

  # Unpack, as dpkg would, into the scratch root.
  dpkg-deb -x "$deb" "$ROOT"
  local bin
  for bin in "$ROOT/usr/sbin/mesoshock-server" "$ROOT/usr/bin/mesoshock"; do
    # The installed binaries must not reach into the build tree for anything.
    if readelf -d "$bin" | grep -E 'RPATH|RUNPATH' | grep -qE "$B|${MESOSHOCK_TEST_SOURCE_DIR:-/nonexistent}"; then
      fail "$bin has a run path into the build tree: $(readelf -d "$bin" | grep -E 'RPATH|RUNPATH')"
    fi
    if ldd "$bin" | grep -q 'not found'; then
      fail "$bin: libraries not found: $(ldd "$bin" | grep 'not found')"
    fi
  done
  ok "packaged binaries resolve every library from the system"
  "$ROOT/usr/sbin/mesoshock-server" --help >"$W/server-help.txt"
  grep -q 'listening on' "$W/server-help.txt" || fail "mesoshock-server --help lacks its description"
  ok "packaged mesoshock-server --help"

  # Man pages: valid gzip, and roff that man renders without a warning.
  local page
  for page in man1/mesoshock.1.gz man8/mesoshock-server.8.gz man8/mesoshock-backup.8.gz; do
    gzip -t "$ROOT/usr/share/man/$page" || fail "$page is not valid gzip"
    if command -v man >/dev/null; then
      local warn name
      warn=$(MANWIDTH=80 man --warnings -l "$ROOT/usr/share/man/$page" 2>&1 >/dev/null || true)
      [ -z "$warn" ] || fail "$page: man warns: $warn"
      name=$(basename "$page" .gz)
      name=${name%.*}
      MANWIDTH=200 man -l "$ROOT/usr/share/man/$page" 2>/dev/null | grep -q "^ *$name - " ||
        fail "$page has no NAME line for $name"
    fi
  done
  ok "man pages"
}

# ---------------------------------------------------------------------------------------------
# unit: the packaged systemd unit.
test_unit() {
  [ -f "$UNIT" ] || fail "no unpacked unit at $UNIT (deploy.package runs first)"
  if ! command -v systemd-analyze >/dev/null; then
    echo "SKIP: systemd-analyze is not installed (apt-get install systemd), so the unit was not verified"
    exit 77
  fi
  # systemd-analyze --root checks ExecStart= and the unit's dependencies inside the root: give
  # it the unpacked package plus this machine's units (multi-user.target, sysinit.target, ...).
  local V=$W/verify-root d out
  rm -rf "$V"
  cp -a "$ROOT" "$V"
  for d in /usr/lib/systemd/system /lib/systemd/system; do
    if [ -d "$d" ]; then cp -rPn "$d"/. "$V/usr/lib/systemd/system/" 2>/dev/null || true; fi
  done
  # MANPATH: Documentation=man:... must name pages the package ships.
  if ! out=$(MANPATH=$ROOT/usr/share/man systemd-analyze verify --root="$V" mesoshock-server.service 2>&1); then
    fail "systemd-analyze verify: $out"
  fi
  # Any output is a warning (unknown directive, bad value, missing man page).
  [ -z "$out" ] || fail "systemd-analyze verify warns: $out"
  ok "systemd-analyze verify: no error, no warning (ExecStart, directives, man pages)"

  # Exposure, systemd's rating of the sandbox from 0 (locked down) to 10: a unit without any
  # hardening rates 9.6 (UNSAFE); the directives of this unit bring it to 1.4 (OK). Above 2.0
  # some of them were lost.
  out=$(systemd-analyze security --offline=yes --root="$V" mesoshock-server.service 2>&1) ||
    fail "systemd-analyze security: $out"
  local level
  level=$(sed -n 's/.*Overall exposure level for mesoshock-server.service: \([0-9.]*\).*/\1/p' <<<"$out")
  [ -n "$level" ] || fail "no exposure level in: $out"
  echo "$out" | grep '✗' | sed 's/^/  not set: /' | cut -c1-110 || true
  "$PY" -c "import sys; sys.exit(0 if float('$level') <= 2.0 else 1)" ||
    fail "exposure level $level > 2.0: hardening lost"
  ok "exposure level $level (<= 2.0)"

  # The settings the server's behaviour depends on (verify above has checked their syntax).
  local props
  props=$(grep -E '^(User|StateDirectory|Restart|RestartPreventExitStatus|KillSignal|CapabilityBoundingSet|ProtectSystem)=' "$UNIT")
  expect_eq "User" "User=mesoshock" "$(grep '^User=' <<<"$props")"
  expect_eq "StateDirectory" "StateDirectory=mesoshock" "$(grep '^StateDirectory=' <<<"$props")"
  expect_eq "Restart" "Restart=on-failure" "$(grep '^Restart=' <<<"$props")"
  # Exit status 2 is a bad configuration: restarting cannot fix it.
  expect_eq "RestartPreventExitStatus" "RestartPreventExitStatus=2" "$(grep '^RestartPreventExitStatus=' <<<"$props")"
  expect_eq "KillSignal" "KillSignal=SIGTERM" "$(grep '^KillSignal=' <<<"$props")"
  expect_eq "CapabilityBoundingSet (empty)" "CapabilityBoundingSet=" "$(grep '^CapabilityBoundingSet=' <<<"$props")"
  expect_eq "ProtectSystem" "ProtectSystem=strict" "$(grep '^ProtectSystem=' <<<"$props")"
  grep -q '^ExecStart=/usr/sbin/mesoshock-server .*--data-dir /var/lib/mesoshock' "$UNIT" ||
    fail "ExecStart does not run /usr/sbin/mesoshock-server on /var/lib/mesoshock"
  ok "ExecStart runs the packaged server on the state directory"
}

# ---------------------------------------------------------------------------------------------
# manifests: deploy/Dockerfile and deploy/k8s/mesoshock.yaml cannot be run here (no container
# engine, no cluster), so their invariants are checked against each other, the package and
# the server's own list of settings.
test_manifests() {
  [ -f "$W/contents.txt" ] || fail "no package contents in $W (deploy.package runs first)"
  if ! "$PY" -c 'import yaml' 2>/dev/null; then
    echo "SKIP: python3 has no yaml module (apt-get install python3-yaml), so the manifests were not checked"
    exit 77
  fi
  "$ROOT/usr/sbin/mesoshock-server" --help >"$W/server-help.txt"
  "$PY" "$(dirname "$0")/check_manifests.py" "${MESOSHOCK_TEST_SOURCE_DIR:?}" "$W/contents.txt" \
    "$W/server-help.txt" || fail "manifests (above)"
}

# ---------------------------------------------------------------------------------------------
# server: the packaged server and client, end to end.
SERVER_PID=""
cleanup_server() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -KILL "$SERVER_PID" 2>/dev/null || true
  fi
}

# start_server STATE_DIR LOG_PREFIX [extra flags]: runs the unit's ExecStart line with the
# package's paths mapped into the scratch root, on a free loopback port; sets SERVER_PID, PORT.
start_server() {
  local state=$1 log=$2
  shift 2
  local exec
  exec=$(sed -n 's/^ExecStart=//p' "$UNIT")
  exec=${exec//\/usr\/sbin\//$ROOT/usr/sbin/}
  exec=${exec//\/etc\/mesoshock\//$ROOT/etc/mesoshock/}
  exec=${exec//\/var\/lib\/mesoshock/$state}
  local -a argv
  read -r -a argv <<<"$exec"
  # The logs exist before the server starts: the background job opens them itself, and the
  # polling below must not race it for the first read.
  : >"$log.out"
  : >"$log.err"
  # Later flags win: a free port instead of the config file's 127.0.0.1:50051.
  "${argv[@]}" --listen 127.0.0.1:0 --workers 1 --stats-interval 0 "$@" >"$log.out" 2>"$log.err" &
  SERVER_PID=$!
  local i
  PORT=""
  for ((i = 0; i < 300; i++)); do
    PORT=$(sed -n 's/^listening on 127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "$log.out")
    [ -n "$PORT" ] && break
    kill -0 "$SERVER_PID" 2>/dev/null || { cat "$log.err" >&2; fail "the server exited at start"; }
    sleep 0.1
  done
  [ -n "$PORT" ] || fail "no 'listening on 127.0.0.1:PORT' line within 30 s"
  ok "packaged server listening on 127.0.0.1:$PORT (ExecStart of the unit, shipped server.conf)"
}

# stop_server LOG_PREFIX: SIGTERM, as systemd's KillSignal sends it; exit status 0 in time.
stop_server() {
  local log=$1 t0 t1 rc=0 limit
  # TimeoutStopSec of the unit: after it systemd kills. A third of it is the budget here.
  limit=$(sed -n 's/^TimeoutStopSec=\([0-9][0-9]*\)s\{0,1\}$/\1/p' "$UNIT")
  [ -n "$limit" ] || fail "TimeoutStopSec of the unit is not a number of seconds"
  t0=$(date +%s.%N)
  kill -TERM "$SERVER_PID"
  wait "$SERVER_PID" || rc=$?
  t1=$(date +%s.%N)
  SERVER_PID=""
  expect_eq "server exit status after SIGTERM" 0 "$rc"
  grep -q 'event=server_stopped' "$log.err" || fail "no server_stopped log line"
  local took
  took=$("$PY" -c "print(round($t1 - $t0, 2))")
  "$PY" -c "import sys; sys.exit(0 if $took < $limit / 3 else 1)" ||
    fail "stopping took ${took} s, over a third of TimeoutStopSec=${limit}s"
  ok "stopped in ${took} s (TimeoutStopSec=${limit}s)"
}

test_server() {
  [ -x "$ROOT/usr/sbin/mesoshock-server" ] || fail "no unpacked package in $ROOT (deploy.package runs first)"
  command -v sqlite3 >/dev/null || fail "sqlite3 is not installed (deploy/bootstrap.sh installs it)"
  trap cleanup_server EXIT
  local CLIENT=$ROOT/usr/bin/mesoshock BACKUP=$ROOT/usr/sbin/mesoshock-backup
  local HEALTH=$ROOT/usr/libexec/mesoshock/mesoshock-healthcheck
  local S=$W/server
  rm -rf "$S"
  mkdir -p "$S/home" "$S/backups"
  # No user or environment setting of the developer's may steer the client or the server.
  local v
  for v in $(env | sed -n 's/^\(MESOSHOCK_[A-Z_]*\)=.*/\1/p'); do
    case "$v" in MESOSHOCK_TEST_*) ;; *) unset "$v" ;; esac
  done
  export HOME=$S/home
  unset XDG_CONFIG_HOME
  local STATE=$S/state
  start_server "$STATE" "$S/server1"
  local SRV=127.0.0.1:$PORT

  # The health check of the container image, on the live server: once with the address given,
  # once derived from MESOSHOCK_LISTEN with a wildcard host, as in the Dockerfile.
  MESOSHOCK_CLIENT=$CLIENT MESOSHOCK_HEALTHCHECK_SERVER=$SRV "$HEALTH" || fail "healthcheck: server reported unhealthy"
  MESOSHOCK_CLIENT=$CLIENT MESOSHOCK_LISTEN=0.0.0.0:$PORT "$HEALTH" || fail "healthcheck via MESOSHOCK_LISTEN failed"
  ok "healthcheck passes on the live server"

  # A small slab job through the packaged client. --watch exits 0 only if the job succeeded.
  local rc=0
  "$CLIENT" submit --server "$SRV" --slab --material ni-alloy-1-fluid --velocity 0.5 --cells 200 \
    --watch >"$S/submit1.out" 2>"$S/submit1.err" || rc=$?
  [ "$rc" -eq 0 ] || { cat "$S/submit1.out" "$S/submit1.err" >&2; fail "submit --watch exited $rc"; }
  local ID1
  ID1=$(head -n 1 "$S/submit1.out")
  [[ "$ID1" =~ ^[A-Za-z0-9_-]+$ ]] || fail "submit printed no job id first: '$ID1'"
  grep -qx "job $ID1 succeeded" "$S/submit1.err" || fail "watch did not report 'job $ID1 succeeded'"
  ok "job $ID1 submitted and watched to success"
  "$CLIENT" show "$ID1" --server "$SRV" --output json >"$S/show1.json"
  expect_eq "job state" JOB_STATE_SUCCEEDED "$(json_get "$S/show1.json" 'd["state"]')"
  "$CLIENT" result "$ID1" --server "$SRV" --output json >"$S/result1.json"
  # The result of a slab run: shock speed and pressure, run statistics, the HDF5 file. For the
  # fluid variant of Ni-based alloy 1 (Table 1: rho0 = 8.26 g/cm^3, C0 = 4.65 km/s, S1 = 1.445)
  # at up = 0.5 km/s the shock is on the Hugoniot: Us = C0 + S1 up = 5.3725 km/s and
  # p = rho0 Us up = 22.19 GPa. 2% is the solver test's tolerance; the run lands within 0.01%.
  # No strength means no elastic precursor: hel_gpa is 0, which the JSON mapping leaves out.
  "$PY" - "$S/result1.json" "$STATE" <<'EOF' || fail "result of $ID1 is not as expected (above)"
import json, os, sys
r = json.load(open(sys.argv[1]))
state = sys.argv[2]
for key in ("us_km_s", "p_cal_gpa", "stats", "field_summary", "hdf5_path"):
    assert key in r, f"result lacks {key}: {sorted(r)}"
us_expected = 4.65 + 1.445 * 0.5
p_expected = 8.26 * us_expected * 0.5
assert abs(r["us_km_s"] - us_expected) < 0.02 * us_expected, f"us_km_s {r['us_km_s']} vs {us_expected}"
assert abs(r["p_cal_gpa"] - p_expected) < 0.02 * p_expected, f"p_cal_gpa {r['p_cal_gpa']} vs {p_expected}"
assert r.get("hel_gpa", 0) == 0, f"hel_gpa {r.get('hel_gpa')} for a material without strength"
assert r["stats"]["cells"] == 200, f"stats.cells {r['stats']['cells']} (a 64-bit integer, printed as a JSON number)"
assert r["stats"]["mass_error"] < 1e-10, f"mass_error {r['stats']['mass_error']}"
h5 = r["hdf5_path"]
assert h5.startswith(state + "/jobs/"), f"hdf5_path {h5} is not under the data dir {state}/jobs"
with open(h5, "rb") as f:
    assert f.read(8) == b"\x89HDF\r\n\x1a\n", f"{h5} is not an HDF5 file"
print(f"ok: result us_km_s={r['us_km_s']:.5f} (expect {us_expected:.4f}), "
      f"p_cal_gpa={r['p_cal_gpa']:.4f} (expect {p_expected:.3f}), HDF5 file present")
EOF

  # A longer job, running while the database is backed up and when SIGTERM comes.
  local ID2
  ID2=$("$CLIENT" submit --server "$SRV" --slab --material ni-alloy-1-fluid --velocity 0.4 --cells 8000)
  local i state2=""
  for ((i = 0; i < 600; i++)); do
    "$CLIENT" show "$ID2" --server "$SRV" --output json >"$S/show2.json"
    state2=$(json_get "$S/show2.json" 'd["state"] + " " + str(d.get("progress", {}).get("fraction", 0) > 0)')
    [ "$state2" = "JOB_STATE_RUNNING True" ] && break
    case "$state2" in JOB_STATE_FAILED* | JOB_STATE_CANCELLED* | JOB_STATE_SUCCEEDED*) break ;; esac
    sleep 0.1
  done
  expect_eq "job $ID2 state (with progress) before the backup" "JOB_STATE_RUNNING True" "$state2"

  # Live backup: the online backup API while the server writes progress of $ID2.
  local out
  out=$("$BACKUP" --data-dir "$STATE" --keep 1 "$S/backups") || fail "mesoshock-backup failed: $out"
  echo "$out"
  local B1
  B1=$(sed -n 's/^backup \(.*\): 2 jobs, schema v[0-9][0-9]*$/\1/p' <<<"$out")
  if [ -z "$B1" ] || [ ! -f "$B1" ]; then
    fail "backup did not report '<file>: 2 jobs, schema vN': $out"
  fi
  expect_eq "integrity of the backup" ok "$(sqlite3 "$B1" 'PRAGMA integrity_check;')"
  expect_eq "jobs in the backup" 2 "$(sqlite3 "$B1" 'SELECT count(*) FROM jobs;')"
  expect_eq "job $ID1 in the backup" succeeded "$(sqlite3 "$B1" "SELECT state FROM jobs WHERE id = '$ID1';")"
  expect_eq "job $ID2 in the backup" running "$(sqlite3 "$B1" "SELECT state FROM jobs WHERE id = '$ID2';")"
  # The stored shock speed is the one the API returned, to the last digit printed.
  "$PY" -c "import sys; a=float(sys.argv[1]); b=float(sys.argv[2]); sys.exit(0 if abs(a-b) <= 1e-12*abs(a) else 1)" \
    "$(sqlite3 "$B1" "SELECT us_km_s FROM jobs WHERE id = '$ID1';")" "$(json_get "$S/result1.json" 'repr(d["us_km_s"])')" ||
    fail "us_km_s of $ID1 in the backup differs from the API's"
  ok "backup holds $ID1 with the API's us_km_s"
  # --keep 1: a second backup (a second later: the names carry the time) replaces the first.
  sleep 1.1
  out=$("$BACKUP" --data-dir "$STATE" --keep 1 --quiet "$S/backups") || fail "second backup failed"
  expect_eq "--quiet output" "" "$out"
  local kept
  kept=$(find "$S/backups" -maxdepth 1 -name 'mesoshock-*.db' | wc -l)
  expect_eq "backups kept with --keep 1" 1 "$kept"
  [ ! -e "$B1" ] || fail "--keep 1 kept the older backup $B1"
  B1=$(find "$S/backups" -maxdepth 1 -name 'mesoshock-*.db')
  # Errors: a missing database is a failure (1), a bad option a usage error (2).
  rc=0
  "$BACKUP" --data-dir "$S/nonexistent" "$S/backups" 2>/dev/null || rc=$?
  expect_eq "exit status without a database" 1 "$rc"
  rc=0
  "$BACKUP" --data-dir "$STATE" --keep 0 "$S/backups" 2>/dev/null || rc=$?
  expect_eq "exit status of --keep 0" 2 "$rc"

  # SIGTERM while $ID2 runs: exit 0 in time, $ID2 requeued (not lost, not failed).
  stop_server "$S/server1"
  if grep -q "job=$ID2 state=succeeded" "$S/server1.err"; then
    echo "note: $ID2 finished before SIGTERM on this fast machine; requeue not exercised"
  else
    expect_eq "job $ID2 after SIGTERM" queued "$(sqlite3 "$STATE/mesoshock.db" "SELECT state FROM jobs WHERE id = '$ID2';")"
    grep -q "job=$ID2 state=queued reason=shutdown" "$S/server1.err" || fail "no requeue log line for $ID2"
  fi
  local schema
  schema=$(sqlite3 "$STATE/mesoshock.db" 'PRAGMA user_version;')
  # Nothing listens now: the health check must say so.
  if MESOSHOCK_CLIENT=$CLIENT MESOSHOCK_HEALTHCHECK_SERVER=$SRV "$HEALTH" 2>/dev/null; then
    fail "healthcheck passed with no server"
  fi
  ok "healthcheck fails with the server stopped"

  # Restore, as docs/deploy.md says: the backup into a data dir with no -wal/-shm, start.
  # --paused: the jobs stay as the start leaves them.
  local STATE2=$S/restored
  mkdir -p "$STATE2"
  install -m 0640 "$B1" "$STATE2/mesoshock.db"
  start_server "$STATE2" "$S/server2" --paused
  SRV=127.0.0.1:$PORT
  "$CLIENT" list --server "$SRV" --output json >"$S/list2.json"
  expect_eq "jobs after restore" 2 "$(json_get "$S/list2.json" 'len(d["jobs"])')"
  "$CLIENT" result "$ID1" --server "$SRV" --output json >"$S/result1-restored.json"
  expect_eq "us_km_s of $ID1 after restore" "$(json_get "$S/result1.json" 'repr(d["us_km_s"])')" \
    "$(json_get "$S/result1-restored.json" 'repr(d["us_km_s"])')"
  # $ID2 was running in the backup; the start requeues what a stopped server left running.
  "$CLIENT" show "$ID2" --server "$SRV" --output json >"$S/show2-restored.json"
  expect_eq "job $ID2 after restore" JOB_STATE_QUEUED "$(json_get "$S/show2-restored.json" 'd["state"]')"
  stop_server "$S/server2"
  expect_eq "schema version after restore and restart" "$schema" "$(sqlite3 "$STATE2/mesoshock.db" 'PRAGMA user_version;')"

  # Remote access as docs/deploy.md sets it up: a token and a self-signed certificate made
  # with openssl. The client must present both; the health check finds them in the same
  # variables the server and client read.
  if command -v openssl >/dev/null; then
    local T=$S/tls
    mkdir -p "$T"
    (umask 027 && openssl rand -hex 32 >"$T/token")
    openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=localhost" \
      -addext "subjectAltName=IP:127.0.0.1,DNS:localhost" \
      -keyout "$T/server.key" -out "$T/server.crt" 2>"$T/openssl.err" ||
      fail "openssl req: $(cat "$T/openssl.err")"
    start_server "$STATE2" "$S/server3" --paused --token-file "$T/token" \
      --tls-cert "$T/server.crt" --tls-key "$T/server.key"
    SRV=127.0.0.1:$PORT
    grep -q 'tls=on auth=token' "$S/server3.err" || fail "server did not start with TLS and a token"
    "$CLIENT" list --server "$SRV" --tls-ca "$T/server.crt" --token-file "$T/token" --output json >"$S/list3.json" ||
      fail "client with TLS and the token refused"
    expect_eq "jobs over TLS with the token" 2 "$(json_get "$S/list3.json" 'len(d["jobs"])')"
    # Without the token: UNAUTHENTICATED, which the client reports as exit status 2.
    rc=0
    "$CLIENT" list --server "$SRV" --tls-ca "$T/server.crt" 2>/dev/null >/dev/null || rc=$?
    expect_eq "client exit status without the token" 2 "$rc"
    MESOSHOCK_CLIENT=$CLIENT MESOSHOCK_LISTEN=0.0.0.0:$PORT MESOSHOCK_TOKEN_FILE=$T/token \
      MESOSHOCK_TLS_CA=$T/server.crt "$HEALTH" || fail "healthcheck with TLS and the token failed"
    if MESOSHOCK_CLIENT=$CLIENT MESOSHOCK_LISTEN=0.0.0.0:$PORT MESOSHOCK_TLS_CA=$T/server.crt "$HEALTH" 2>/dev/null; then
      fail "healthcheck passed without the token"
    fi
    ok "TLS and token: client and health check pass with them, fail without the token"
    stop_server "$S/server3"
  else
    echo "note: openssl not installed; the TLS and token setup of docs/deploy.md was not exercised"
  fi
  trap - EXIT
}

case "$mode" in
  package) test_package ;;
  unit) test_unit ;;
  server) test_server ;;
  manifests) test_manifests ;;
  *) fail "unknown mode $mode" ;;
esac
echo "PASS: deploy $mode"
