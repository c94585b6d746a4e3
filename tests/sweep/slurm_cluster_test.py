"""The small spider sweep through a real single-node Slurm cluster, compared with a local run.

Installs Debian's slurm-wlm and munge with apt-get when they are missing (needs root), starts
munged, slurmctld and slurmd on this machine from a generated slurm.conf in a temporary folder
(free ports, state and logs in that folder, nothing under /etc touched), submits the sweep as a
job array with `scripts/sweep submit --wait`, and checks that the gathered summary has the same
rows and the same numbers (to 1e-9) as `scripts/sweep run` of the same sweep, and that the
array tasks got the partition, time and memory the sweep file asks for. Stops the daemons it
started. Exits 77 (ctest's SKIP_RETURN_CODE) with a SKIP message when the cluster cannot be
had: not root and Slurm missing, apt-get failing, or daemons that do not come up.
"""
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import sweep_support as S
from sweeplib import summary

SKIP = 77
PACKAGES = ("slurm-wlm", "munge")
PROGRAMS = ("munged", "slurmctld", "slurmd", "sbatch", "sinfo", "scontrol")
CLUSTER = None


class Unavailable(Exception):
    pass


def say(msg):
    print(f"slurm_cluster_test: {msg}", flush=True)


def ensure_packages():
    missing = [p for p in PROGRAMS if not shutil.which(p)]
    if not missing:
        return
    if os.geteuid() != 0:
        raise Unavailable(f"Slurm is not installed ({', '.join(missing)} missing) and installing it needs root: "
                          f"apt-get install {' '.join(PACKAGES)}")
    if not shutil.which("apt-get"):
        raise Unavailable(f"{', '.join(missing)} missing and there is no apt-get to install {' '.join(PACKAGES)}")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    install = ["apt-get", "install", "-y", "--no-install-recommends", *PACKAGES]
    say(f"installing {' '.join(PACKAGES)}: {' '.join(install)}")
    p = subprocess.run(install, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        say("apt-get install failed; trying again after apt-get update")
        subprocess.run(["apt-get", "update"], env=env, capture_output=True, text=True)
        p = subprocess.run(install, env=env, capture_output=True, text=True)
    missing = [q for q in PROGRAMS if not shutil.which(q)]
    if p.returncode != 0 or missing:
        raise Unavailable(f"could not install {' '.join(PACKAGES)} (apt-get exit {p.returncode}; still missing: "
                          f"{', '.join(missing) or 'none'}): {p.stderr.strip()[-500:]}")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tail(path, n=15):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return f"({path} not written)\n"


class Cluster:
    """munged + slurmctld + slurmd on localhost, everything in one temporary folder."""

    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="trajopt-slurm-")
        self.procs = []
        self.env = dict(os.environ, SLURM_CONF=os.path.join(self.dir, "slurm.conf"))
        self.partition = "sweeptest"

    def path(self, *parts):
        return os.path.join(self.dir, *parts)

    def spawn(self, name, cmd):
        log = open(self.path("log", f"{name}.out"), "wb")
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=self.env)
        log.close()
        self.procs.append((name, p))
        return p

    def start(self):
        for d in ("munge-key", "munge", "state", "spool", "log"):
            os.makedirs(self.path(d))
        os.chmod(self.path("munge-key"), 0o700)
        with open(self.path("munge-key", "munge.key"), "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(self.path("munge-key", "munge.key"), 0o400)
        os.chmod(self.dir, 0o755)
        socket_path = self.path("munge", "munge.socket")
        self.spawn("munged", ["munged", "-F", "-f", f"--key-file={self.path('munge-key', 'munge.key')}",
                              f"--socket={socket_path}", f"--pid-file={self.path('munge', 'munged.pid')}",
                              f"--log-file={self.path('log', 'munged.log')}",
                              f"--seed-file={self.path('munge', 'munged.seed')}"])
        self.wait_for(lambda: os.path.exists(socket_path), 15, "munged did not create its socket")

        host = socket.gethostname().split(".")[0]
        p = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, env=self.env)
        node = next((ln for ln in p.stdout.splitlines() if ln.startswith("NodeName=")), None)
        if node is None:
            raise Unavailable(f"`slurmd -C` does not describe this node: {p.stdout.strip()} {p.stderr.strip()}")
        conf = f"""\
ClusterName=trajoptsweeptest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket_path}
SlurmUser=root
SlurmdUser=root
StateSaveLocation={self.path('state')}
SlurmdSpoolDir={self.path('spool')}
SlurmctldPidFile={self.path('slurmctld.pid')}
SlurmdPidFile={self.path('slurmd.pid')}
SlurmctldLogFile={self.path('log', 'slurmctld.log')}
SlurmdLogFile={self.path('log', 'slurmd.log')}
PlugStackConfig={self.path('plugstack.conf')}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MailProg=/bin/true
{node} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName={self.partition} Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""
        with open(self.env["SLURM_CONF"], "w", encoding="utf-8") as f:
            f.write(conf)
        open(self.path("plugstack.conf"), "w").close()
        self.spawn("slurmctld", ["slurmctld", "-D", "-f", self.env["SLURM_CONF"]])
        self.spawn("slurmd", ["slurmd", "-D", "-f", self.env["SLURM_CONF"]])

        def idle():
            q = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True, text=True, env=self.env)
            return q.returncode == 0 and q.stdout.strip() in ("idle", "mixed", "allocated")
        self.wait_for(idle, 60, "the node did not become idle")
        say(f"cluster up in {self.dir}: {node.split()[0]}, partition {self.partition}")

    def wait_for(self, ready, seconds, what):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            for name, p in self.procs:
                if p.poll() is not None:
                    raise Unavailable(f"{name} exited with {p.returncode}:\n{tail(self.path('log', name + '.out'))}"
                                      f"{tail(self.path('log', name + '.log'))}")
            if ready():
                return
            time.sleep(0.2)
        logs = "".join(f"--- {n}:\n{tail(self.path('log', n + '.log'))}" for n in ("slurmctld", "slurmd", "munged"))
        raise Unavailable(f"{what} within {seconds} s:\n{logs}")

    def stop(self):
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.procs = []
        shutil.rmtree(self.dir, ignore_errors=True)


class SlurmSweepTest(unittest.TestCase):
    def test_slurm_array_matches_the_local_run(self):
        tmp = os.path.join(CLUSTER.dir, "sweeps")
        os.makedirs(tmp)
        slurm = {"partition": CLUSTER.partition, "time": 10, "mem": "200M", "cpus_per_task": 1}
        path = S.small_spider_sweep(tmp, output="slurm-out", extra={"slurm": slurm})
        p = S.run_sweep("run", path, "--out", os.path.join(tmp, "local-out"), "--trajopt", S.trajopt(), "--workers", "2")
        self.assertEqual(p.returncode, 0, p.stderr)
        # 6 variants in array tasks of 2: chunks run their variants one after the other
        p = S.run_sweep("submit", path, "--wait", "--chunk", "2", "--trajopt", S.trajopt(), env=CLUSTER.env, timeout=900)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        job = re.search(r"submitted job array (\d+)", p.stderr).group(1)

        local = summary.read(os.path.join(tmp, "local-out", "summary.csv"))
        remote = summary.read(os.path.join(tmp, "slurm-out", "summary.csv"))
        self.assertEqual(len(local), 6)
        self.assertEqual(summary.compare(local, remote, tol=1e-9), [])
        self.assertEqual({r["status"] for r in remote} - {"converged", "not_converged"}, set())
        tasks = set()
        for r in remote:
            rec = S.read_json(os.path.join(tmp, "slurm-out", r["variant"], "variant.json"))
            self.assertTrue(rec["slurm_job"].startswith(job + "_"), rec)
            tasks.add(rec["slurm_job"])
            self.assertTrue(r["worker"].startswith(f"slurm{job}_"), r["worker"])
        self.assertEqual(len(tasks), 3)

        # the array tasks got what the sweep file asked for
        show = subprocess.run(["scontrol", "show", "job", job], capture_output=True, text=True, env=CLUSTER.env)
        self.assertEqual(show.returncode, 0, show.stderr)
        self.assertEqual(len(re.findall(r"ArrayTaskId=", show.stdout)), 3, show.stdout)
        self.assertIn(f"Partition={CLUSTER.partition}", show.stdout)
        self.assertIn("TimeLimit=00:10:00", show.stdout)
        self.assertRegex(show.stdout, r"MinMemoryNode=200M|mem=200M")

        # gather again from the folder alone gives the same file
        with open(os.path.join(tmp, "slurm-out", "summary.csv"), encoding="utf-8") as f:
            first = f.read()
        p = S.run_sweep("gather", os.path.join(tmp, "slurm-out"))
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(tmp, "slurm-out", "summary.csv"), encoding="utf-8") as f:
            self.assertEqual(f.read(), first)
        # a second submit has nothing to do (resume)
        p = S.run_sweep("submit", path, "--trajopt", S.trajopt(), env=CLUSTER.env)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("nothing to submit", p.stderr)


def main():
    global CLUSTER
    try:
        S.trajopt()
        ensure_packages()
        CLUSTER = Cluster()
        try:
            CLUSTER.start()
        except BaseException:
            CLUSTER.stop()
            raise
    except Unavailable as e:
        print(f"SKIP: no single-node Slurm cluster could be started here: {e}", flush=True)
        return SKIP
    try:
        result = unittest.main(argv=[sys.argv[0]] + sys.argv[1:], exit=False, verbosity=2).result
        return 0 if result.wasSuccessful() else 1
    finally:
        CLUSTER.stop()


if __name__ == "__main__":
    sys.exit(main())
