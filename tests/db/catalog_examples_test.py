#!/usr/bin/env python3
"""Runs every example query of docs/catalog.md on a catalog and checks that each returns rows.

The queries are the statements of the doc's ```sql blocks and the `chuteflow query ...` and
`sqlite3 ... "SQL"` lines of its ```sh blocks. A query that fails or returns no row fails the
test, naming the query; so does a doc with fewer than MIN_QUERIES examples (the parser lost them).

Usage: catalog_examples_test.py --doc docs/catalog.md --catalog example.db --chuteflow BIN
"""
import argparse
import json
import re
import shlex
import sqlite3
import subprocess
import sys

MIN_QUERIES = 15


def blocks(text, language):
    return re.findall(r"```" + language + r"\n(.*?)```", text, flags=re.S)


def sql_statements(text):
    for block in blocks(text, "sql"):
        for statement in block.split(";"):
            if statement.strip():
                yield statement.strip()


def shell_lines(text):
    for block in blocks(text, "sh"):
        for line in block.splitlines():
            words = shlex.split(line, comments=True)
            if words[:2] == ["chuteflow", "query"] or words[:1] == ["sqlite3"]:
                yield words


def sql_rows(catalog, statement):
    with sqlite3.connect(f"file:{catalog}?mode=ro", uri=True) as connection:
        return connection.execute(statement).fetchall()


def command_rows(catalog, chuteflow, words):
    if words[0] == "sqlite3":
        return len(sql_rows(catalog, words[-1]))
    arguments = words[1:] + ["--catalog", catalog]
    if "--format" not in words:
        arguments += ["--format", "json"]
    output_format = arguments[arguments.index("--format") + 1]
    result = subprocess.run([chuteflow] + arguments, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise RuntimeError(result.stderr.strip())
    if output_format == "json":
        return len(json.loads(result.stdout))
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    return len(lines) - (2 if output_format == "table" else 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--doc", required=True)
    parser.add_argument("--catalog", required=True)
    parser.add_argument("--chuteflow", required=True)
    args = parser.parse_args()
    with open(args.doc, encoding="utf-8") as doc:
        text = doc.read()

    failures, count = [], 0
    for statement in sql_statements(text):
        count += 1
        try:
            rows = len(sql_rows(args.catalog, statement))
        except sqlite3.Error as error:
            failures.append(f"{statement}\n  -> {error}")
            continue
        if rows == 0:
            failures.append(f"{statement}\n  -> no rows")
    for words in shell_lines(text):
        count += 1
        try:
            rows = command_rows(args.catalog, args.chuteflow, words)
        except (RuntimeError, sqlite3.Error) as error:
            failures.append(f"{shlex.join(words)}\n  -> {error}")
            continue
        if rows <= 0:
            failures.append(f"{shlex.join(words)}\n  -> no rows")

    print(f"{count} example queries of {args.doc} run on {args.catalog}")
    if count < MIN_QUERIES:
        failures.append(f"only {count} example queries found (expected at least {MIN_QUERIES})")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
