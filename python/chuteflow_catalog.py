#!/usr/bin/env python3
"""Read a chuteflow catalog from Python: its views as lists of dicts, or as CSV.

Standard library only (sqlite3, csv). The catalog is opened read-only; the views and their
columns are those of docs/catalog.md. Recipes for the common questions: docs/python.md.

    from chuteflow_catalog import Catalog
    catalog = Catalog("chuteflow.db")
    steady = catalog.rows("bulk", "status = 'steady' AND theta_deg >= ?", [26])
    ke = catalog.time_series(steady[0]["flow_run_id"], "ke")
    laws = catalog.fit_laws(1)

From a shell: python3 python/chuteflow_catalog.py chuteflow.db bulk --where "theta_deg = 30"
"""
import argparse
import csv
import io
import sqlite3
import sys

__all__ = ["Catalog", "CatalogError", "write_csv"]


class CatalogError(Exception):
    """A file that is not a readable catalog, or a view it does not have."""


class Catalog:
    """A read-only connection to a catalog file (the SQLite file, e.g. chuteflow.db)."""

    def __init__(self, path):
        self.path = str(path)
        try:
            self._connection = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True)
            self._connection.row_factory = sqlite3.Row
            application_id = self._connection.execute("PRAGMA application_id").fetchone()[0]
            names = self._connection.execute(
                "SELECT name FROM sqlite_schema WHERE type = 'view' ORDER BY name").fetchall()
        except sqlite3.Error as error:
            raise CatalogError(f"{self.path}: cannot be read as a catalog ({error})") from None
        if application_id != 0x43464C57:
            raise CatalogError(f"{self.path}: not a chuteflow catalog "
                               f"(application_id {application_id})")
        self._views = [row[0] for row in names]

    def close(self):
        self._connection.close()

    def __enter__(self):
        return self

    def __exit__(self, *exception):
        self.close()

    def views(self):
        """The names of the catalog's views."""
        return list(self._views)

    def rows(self, view, where=None, parameters=(), order_by=None):
        """The rows of `view` as a list of dicts (column -> value; NULL is None).

        `where` is an SQL expression over the view's columns, with `?` placeholders for
        `parameters`; `order_by` a column list, e.g. "theta_deg, run_id"."""
        if view not in self._views:
            raise CatalogError(f"{self.path}: no view '{view}'; the views are "
                               + ", ".join(self._views))
        sql = f'SELECT * FROM "{view}"'
        if where:
            sql += f" WHERE ({where})"
        if order_by:
            sql += f" ORDER BY {order_by}"
        try:
            return [dict(row) for row in self._connection.execute(sql, list(parameters))]
        except sqlite3.Error as error:
            raise CatalogError(f"{self.path}: {view} where {where!r}: {error}") from None

    def time_series(self, flow_run_id, quantity, series="flow"):
        """A flow's series `quantity` (e.g. "ke", "y_com", "surface_height") as two lists,
        (t, value), in sample order."""
        rows = self.rows("time_series", "flow_run_id = ? AND series = ? AND quantity = ?",
                         [flow_run_id, series, quantity], order_by="i")
        return [row["t"] for row in rows], [row["value"] for row in rows]

    def profile(self, sample_run_id, field, profile="steady"):
        """A sampled run's measured profile of `field` (e.g. "vx", "phi", "friction") as three
        lists, (y, value, err), from the base up."""
        rows = self.rows("profiles",
                         "run_id = ? AND prediction_id IS NULL AND profile = ? AND field = ?",
                         [sample_run_id, profile, field], order_by="bin")
        return ([row["y"] for row in rows], [row["value"] for row in rows],
                [row["err"] for row in rows])

    def fit_laws(self, fit_id):
        """A fit's laws: {law: {"model": name, "parameters": {name: {"value", "std_err",
        "identifiable"}}}}, e.g. laws["mu"]["parameters"]["mu_s"]["value"]."""
        laws = {}
        for row in self.rows("fits", "fit_id = ?", [fit_id], order_by="law, parameter"):
            law = laws.setdefault(row["law"], {"model": row["model"], "parameters": {}})
            law["parameters"][row["parameter"]] = {
                "value": row["value"],
                "std_err": row["std_err"],
                "identifiable": bool(row["identifiable"]),
            }
        return laws


def write_csv(rows, out):
    """Writes a list of dicts (Catalog.rows) as CSV with a header; None becomes an empty field.
    Reals are written with repr, which reads back to the same double."""
    if not rows:
        return
    writer = csv.DictWriter(out, fieldnames=list(rows[0].keys()), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: ("" if value is None else repr(value) if isinstance(value, float)
                               else value) for key, value in row.items()})


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Print a catalog view as CSV.",
        epilog='example: chuteflow_catalog.py chuteflow.db bulk --where "status = \'steady\'"')
    parser.add_argument("catalog", help="the catalog file, e.g. chuteflow.db")
    parser.add_argument("view", help="a view of docs/catalog.md, e.g. bulk, time_series, fits")
    parser.add_argument("--where", help="an SQL expression over the view's columns")
    parser.add_argument("--order-by", help="columns to sort by, e.g. theta_deg")
    args = parser.parse_args(argv)
    try:
        with Catalog(args.catalog) as catalog:
            text = io.StringIO()
            write_csv(catalog.rows(args.view, args.where, order_by=args.order_by), text)
    except CatalogError as error:
        print(f"chuteflow_catalog: {error}", file=sys.stderr)
        return 1
    sys.stdout.write(text.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
