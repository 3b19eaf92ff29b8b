#!/usr/bin/env python3
"""Loads OMPL benchmark logs into an SQLite database the way OMPL's
scripts/ompl_benchmark_statistics.py (readBenchmarkLog, OMPL 1.5/1.6) does, then prints what it
read, one line per planner: "<planner> <runs> <solved runs> <sum of problem ids>".

Written from the script's parser (not copied): the same line order, the same token tests
(token 1 is "version", token 0 is "Experiment"/"Running", a "Starting" prefix, the required
<<<| ... |>>> setup block and the optional cpu-info block, the "random seed" / "seconds per run" /
"MB per run" suffixes, the optional "runs per planner" line, "seconds spent to collect the data",
the optional "<n> enum ..." line and its "name|value|..." lines, "<n> planners"), then per
planner: its name line, "<n> common properties" and that many lines, "<n> properties for each
run" with "<name words> <TYPE>" lines (each becomes `ALTER TABLE runs ADD name TYPE`), "<n> runs"
and that many lines split on "; " with the last piece dropped (empty, "nan" and "inf" become
NULL), inserted as one row each, and then "." (or a progress block). SQLite raises on a wrong
value count or a column name it cannot take, exactly where the real script would fail.

Usage: test_bench_ompl_log.py LOG...   (exit 0 and the summary on success, 1 with the error)
"""
import sqlite3
import sys


class LogError(Exception):
    pass


def tokens_match(tokens, expected):
    try:
        return all(tokens[i] == v for i, v in expected.items())
    except IndexError:
        return False


def read_value(f, index, expected, required, name):
    pos = f.tell()
    line = f.readline()
    tokens = line.split()
    if expected and not tokens_match(tokens, expected):
        f.seek(pos)
        if required:
            raise LogError("unable to read " + name + ": " + repr(line))
        return None
    if not tokens:
        raise LogError("unable to read " + name + ": empty line")
    return tokens[index]


def read_block(f, required):
    pos = f.tell()
    line = f.readline()
    if not line.startswith("<<<|"):
        if required:
            raise LogError("expected <<<| block, got " + repr(line))
        f.seek(pos)
        return None
    value = ""
    line = f.readline()
    while not line.startswith("|>>>"):
        if line == "":
            raise LogError("block not closed by |>>>")
        value += line
        line = f.readline()
    return value


def load(db, filename):
    c = db.cursor()
    with open(filename, "r") as f:
        pos = f.tell()
        lib = read_value(f, 0, {1: "version"}, False, "library") or "OMPL"
        f.seek(pos)
        version = read_value(f, -1, {1: "version"}, False, "version") or "0.0.0"
        expname = read_value(f, -1, {0: "Experiment"}, True, "experiment name")
        nprops = int(read_value(f, 0, {-2: "experiment", -1: "properties"}, False, "experiment properties") or 0)
        for _ in range(nprops):
            f.readline()
        hostname = read_value(f, -1, {0: "Running"}, True, "hostname")
        line = f.readline()
        if not line.startswith("Starting"):
            raise LogError("expected 'Starting at ...', got " + repr(line))
        date = " ".join(line.split()[2:])
        setup = read_block(f, True)
        cpuinfo = read_block(f, False)
        seed = read_value(f, 0, {-2: "random", -1: "seed"}, True, "random seed")
        timelimit = float(read_value(f, 0, {-3: "seconds", -2: "per", -1: "run"}, True, "time limit"))
        memlimit = float(read_value(f, 0, {-3: "MB", -2: "per", -1: "run"}, True, "memory limit"))
        runs = read_value(f, 0, {-3: "runs", -2: "per", -1: "planner"}, False, "runs per planner")
        runcount = int(runs) if runs is not None else -1
        total = float(read_value(f, 0, {-3: "collect", -2: "the", -1: "data"}, True, "total time"))
        nenums = read_value(f, 0, {-2: "enum"}, False, "enum count")
        for _ in range(int(nenums or 0)):
            enum = f.readline()[:-1].split("|")
            c.execute("SELECT * FROM enums WHERE name IS ?", (enum[0],))
            if c.fetchone() is None:
                for j in range(len(enum) - 1):
                    c.execute("INSERT INTO enums VALUES (?,?,?)", (enum[0], j, enum[j + 1]))
        c.execute("INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, "
                  "cpuinfo, date, seed, setup) VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                  (expname, total, timelimit, memlimit, runcount, lib + " " + version, hostname, cpuinfo, date,
                   seed, setup))
        exp_id = c.lastrowid
        nplanners = int(read_value(f, 0, {-1: "planners"}, True, "planner count"))
        for _ in range(nplanners):
            name = f.readline()[:-1]
            ncommon = int(f.readline().split()[0])
            settings = ""
            for _ in range(ncommon):
                settings += f.readline() + ";"
            c.execute("INSERT INTO plannerConfigs VALUES (?,?,?)", (None, name, settings))
            planner_id = c.lastrowid
            c.execute("PRAGMA table_info(runs)")
            columns = [col[1] for col in c.fetchall()]
            nprop = int(f.readline().split()[0])
            names = ["experimentid", "plannerid"]
            for _ in range(nprop):
                field = f.readline().split()
                pname = "_".join(field[:-1])
                if pname not in columns:
                    c.execute("ALTER TABLE runs ADD %s %s" % (pname, field[-1]))
                    columns.append(pname)
                names.append(pname)
            insert = "INSERT INTO runs (" + ",".join(names) + ") VALUES (" + ",".join("?" * len(names)) + ")"
            nruns = int(f.readline().split()[0])
            for _ in range(nruns):
                values = [None if not x or x == "nan" or x == "inf" else x for x in f.readline().split("; ")[:-1]]
                c.execute(insert, tuple([exp_id, planner_id] + values))
            end = f.readline().strip()
            if end != ".":
                raise LogError("planner %s: expected '.', got %r (progress data is not written by posture)" % (name, end))
        if f.readline() != "":
            raise LogError("text after the last planner")


def main(argv):
    db = sqlite3.connect(":memory:")
    db.executescript("""
        CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL,
            timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024),
            cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT);
        CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
        CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
        CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
            FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
            FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);""")
    try:
        for filename in argv[1:]:
            load(db, filename)
    except (LogError, sqlite3.Error, ValueError) as e:
        print("error: %s" % e)
        return 1
    c = db.cursor()
    for pid, name in c.execute("SELECT id, name FROM plannerConfigs ORDER BY id").fetchall():
        n, solved, problems = c.execute(
            "SELECT count(*), sum(solved), sum(problem) FROM runs WHERE plannerid = ?", (pid,)).fetchone()
        print("%s %d %d %d" % (name, n, int(solved or 0), int(problems or 0)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
