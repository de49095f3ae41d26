"""Invariants of deploy/Dockerfile and deploy/k8s/mesoshock.yaml, which cannot be run here.

usage: check_manifests.py SOURCE_DIR PACKAGE_CONTENTS SERVER_HELP
  PACKAGE_CONTENTS: "mode ./path" lines of the built .deb (deploy_test.sh package)
  SERVER_HELP: the output of the packaged `mesoshock-server --help`

Checked against each other, the package and the server's own list of settings: the paths the
image runs are in the package, every MESOSHOCK_* variable set is one the server reads (a
misspelt one would be ignored without a word), the pod runs as the image's uid, one replica
with Recreate (one SQLite writer), gRPC probes on the served port, the state on the PVC.
"""
import re
import sys

import yaml

src, contents_file, help_file = sys.argv[1:4]
packaged = {line.split()[1][1:] for line in open(contents_file)}  # "./usr/x" -> "/usr/x"
keys = set(re.findall(r"--([a-z][a-z-]+)", open(help_file).read())) - {"help", "config"}
server_env = {"MESOSHOCK_" + k.upper().replace("-", "_") for k in keys} | {"MESOSHOCK_CONFIG"}
assert {"MESOSHOCK_LISTEN", "MESOSHOCK_DATA_DIR", "MESOSHOCK_WORKERS", "MESOSHOCK_TOKEN_FILE",
        "MESOSHOCK_INSECURE_ALLOW_REMOTE"} <= server_env, f"--help lists {sorted(keys)}"

checks = 0


def check(cond, what):
    global checks
    if not cond:
        sys.exit(f"FAIL: {what}")
    checks += 1


# --- Dockerfile ------------------------------------------------------------------------------
df = open(f"{src}/deploy/Dockerfile").read()
joined = re.sub(r"\\\n", " ", df)  # continued lines as one
instr = [l.strip() for l in joined.splitlines() if l.strip() and not l.strip().startswith("#")]
from_at = [i for i, l in enumerate(instr) if l.startswith("FROM ")]
froms = [instr[i].split()[1:] for i in from_at]
check(froms == [["debian:12", "AS", "build"], ["debian:12-slim"]], f"stages {froms}")
build, runtime = instr[from_at[0]:from_at[1]], instr[from_at[1]:]
check(any("/src/deploy/bootstrap.sh" in l for l in build if l.startswith("RUN")),
      "the build stage runs deploy/bootstrap.sh")
check(any("cpack -G DEB" in l for l in build if l.startswith("RUN")), "the build stage makes the .deb")
check(any("apt-get install" in l and "/tmp/mesoshock.deb" in l for l in runtime),
      "the runtime stage installs the .deb (its Depends bring the runtime libraries)")
uid = int(re.search(r"ARG MESOSHOCK_UID=(\d+)", df).group(1))
user = [l.split()[1] for l in runtime if l.startswith("USER ")]
check(user == ["${MESOSHOCK_UID}:${MESOSHOCK_UID}"] and uid >= 1000, f"non-root USER {user} ({uid})")
check("VOLUME /var/lib/mesoshock" in runtime, "VOLUME /var/lib/mesoshock")
check("EXPOSE 50051" in runtime, "EXPOSE 50051")
env_lines = " ".join(l for l in runtime if l.startswith("ENV "))
env = dict(re.findall(r"(MESOSHOCK_[A-Z_]+)=(\S+)", env_lines))
check(set(env) <= server_env, f"Dockerfile ENV the server does not read: {set(env) - server_env}")
check(env.get("MESOSHOCK_DATA_DIR") == "/var/lib/mesoshock", "the data dir is the volume")
check(env.get("MESOSHOCK_LISTEN", "").endswith(":50051"), "listens on the exposed port")
hc = [l for l in runtime if l.startswith("HEALTHCHECK")]
check(len(hc) == 1 and '"/usr/libexec/mesoshock/mesoshock-healthcheck"' in hc[0], f"HEALTHCHECK {hc}")
check("/usr/libexec/mesoshock/mesoshock-healthcheck" in packaged, "the health check is packaged")
ep = [l for l in runtime if l.startswith("ENTRYPOINT")]
check(ep == ['ENTRYPOINT ["/usr/sbin/mesoshock-server"]'], f"ENTRYPOINT {ep}")
check("/usr/sbin/mesoshock-server" in packaged, "the entrypoint is packaged")
cmd = [l for l in runtime if l.startswith("CMD")]
check(cmd == ['CMD ["--config", "/etc/mesoshock/server.conf"]'] and
      "/etc/mesoshock/server.conf" in packaged, f"CMD {cmd} reads the packaged config")
print(f"ok: Dockerfile: two stages, package installed, uid {uid}, volume, port 50051, "
      "env, health check, entrypoint")

# --- Kubernetes ------------------------------------------------------------------------------
docs = [d for d in yaml.safe_load_all(open(f"{src}/deploy/k8s/mesoshock.yaml")) if d]
by_kind = {d["kind"]: d for d in docs}
check(len(by_kind) == len(docs), "one object of each kind")
check(sorted(by_kind) == ["Deployment", "NetworkPolicy", "PersistentVolumeClaim", "Service"],
      f"kinds {sorted(by_kind)}")
dep = by_kind["Deployment"]["spec"]
# One writer of the SQLite database: one replica, and no overlap of old and new pod.
check(dep["replicas"] == 1, f"replicas {dep['replicas']}")
check(dep["strategy"] == {"type": "Recreate"}, f"strategy {dep['strategy']}")
pod = dep["template"]["spec"]
labels = dep["template"]["metadata"]["labels"]
check(dep["selector"]["matchLabels"].items() <= labels.items(), "the selector matches the pod")
sc = pod["securityContext"]
check(sc["runAsNonRoot"] is True and sc["runAsUser"] == uid and sc["runAsGroup"] == uid and
      sc["fsGroup"] == uid, f"the pod runs as the image's uid {uid}: {sc}")
check(sc["seccompProfile"]["type"] == "RuntimeDefault", "seccomp")
(c,) = pod["containers"]
csc = c["securityContext"]
check(csc["readOnlyRootFilesystem"] is True and csc["allowPrivilegeEscalation"] is False and
      csc["capabilities"]["drop"] == ["ALL"], f"container securityContext {csc}")
check(c["args"] == ["--config", "/etc/mesoshock/server.conf"], f"args {c['args']}")
cenv = {e["name"]: e["value"] for e in c["env"]}
check(set(cenv) <= server_env, f"env the server does not read: {set(cenv) - server_env}")
port = {p["name"]: p["containerPort"] for p in c["ports"]}["grpc"]
check(cenv["MESOSHOCK_LISTEN"] == f"0.0.0.0:{port}", "listens on the container port")
for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
    check(c[probe]["grpc"]["port"] == port, f"{probe} is a gRPC health probe on port {port}")
# Workers = CPU limit: with 0 the server counts the node's CPUs, not the pod's share.
check(int(cenv["MESOSHOCK_WORKERS"]) == int(c["resources"]["limits"]["cpu"]),
      "MESOSHOCK_WORKERS equals the CPU limit")
for k in ("requests", "limits"):
    check({"cpu", "memory"} <= set(c["resources"][k]), f"resources.{k} cpu and memory")
mounts = {m["name"]: m["mountPath"] for m in c["volumeMounts"]}
vols = {v["name"]: v for v in pod["volumes"]}
pvc = by_kind["PersistentVolumeClaim"]
check(mounts["data"] == cenv["MESOSHOCK_DATA_DIR"] == "/var/lib/mesoshock", "the state is on /data")
check(vols["data"]["persistentVolumeClaim"]["claimName"] == pvc["metadata"]["name"], "the PVC")
check(pvc["spec"]["accessModes"] == ["ReadWriteOnce"], "ReadWriteOnce")
check(cenv["MESOSHOCK_TOKEN_FILE"].startswith(mounts["token"] + "/") and "secret" in vols["token"],
      "the token file is on the secret volume")
check(mounts.get("tmp") == "/tmp" and "emptyDir" in vols["tmp"], "a writable /tmp")
check(pod["terminationGracePeriodSeconds"] >= 30, "grace period for the SIGTERM shutdown")
svc = by_kind["Service"]["spec"]
check(svc["type"] == "ClusterIP" and svc["selector"].items() <= labels.items(),
      "a ClusterIP Service selecting the pod")
check(svc["ports"][0]["port"] == port and svc["ports"][0]["targetPort"] in ("grpc", port),
      f"Service ports {svc['ports']}")
np = by_kind["NetworkPolicy"]["spec"]
check(np["podSelector"]["matchLabels"].items() <= labels.items(), "the NetworkPolicy selects the pod")
check(np["ingress"][0]["ports"][0]["port"] == port, "the NetworkPolicy opens the served port")
print(f"ok: Kubernetes: 1 replica, Recreate, gRPC probes on {port}, non-root read-only pod, "
      f"PVC, Service, NetworkPolicy ({checks} checks in all)")
