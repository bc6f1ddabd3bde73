#!/usr/bin/env python3
"""python/chuteflow_catalog.py on a real catalog file (example_catalog_writer's): the recipes of
docs/python.md return the values the writer stored, exactly (the catalog keeps doubles bit for
bit, so equality is the tolerance), and bad input is a CatalogError naming what is wrong.

Usage: reader_test.py CATALOG  (PYTHONPATH holds python/)
"""
import io
import math
import os
import subprocess
import sys
import tempfile
import unittest

import chuteflow_catalog
from chuteflow_catalog import Catalog, CatalogError

CATALOG = sys.argv.pop(1)


class Recipes(unittest.TestCase):
    def setUp(self):
        self.catalog = Catalog(CATALOG)

    def tearDown(self):
        self.catalog.close()

    def test_all_steady_rows_of_a_study_with_the_angles_the_workflow_wrote(self):
        rows = self.catalog.rows("bulk", "status = 'steady'", order_by="theta_deg")
        self.assertEqual([row["theta_deg"] for row in rows], [26, 28, 30])
        # stored as 29.999999999999996 (back from radians): the view gives the workflow's 30
        self.assertEqual(len(self.catalog.rows("bulk", "theta_deg = ?", [30])), 1)
        self.assertEqual(rows[2]["mu"], math.tan(math.radians(30.0)))
        for row in rows:
            self.assertIsNotNone(row["flow_run_id"])
            self.assertEqual(len(row["scene_hash"]), 64)

    def test_this_runs_time_series_from_its_bulk_row(self):
        row = self.catalog.rows("bulk", "theta_deg = 28")[0]
        t, ke = self.catalog.time_series(row["flow_run_id"], "ke")
        self.assertEqual(len(t), 201)
        self.assertEqual(t[:3], [0.0, 0.5, 1.0])
        plateau = 0.02 * (28.0 - 24.0)
        self.assertAlmostEqual(ke[-1], plateau * (1 - math.exp(-10.0)) * (1 + 0.02 * math.sin(80.0)),
                               places=15)

    def test_a_profile_from_the_base_up(self):
        row = self.catalog.rows("bulk", "theta_deg = 26")[0]
        y, vx, err = self.catalog.profile(row["run_id"], "vx")
        self.assertEqual(len(y), 20)
        self.assertEqual(y, sorted(y))
        self.assertEqual(vx[4], 0.8 * 2.25 ** 1.5)
        self.assertEqual(err[4], 0.01 * vx[4])

    def test_a_fits_laws(self):
        laws = self.catalog.fit_laws(1)
        self.assertEqual(laws["mu"]["model"], "mk")
        self.assertEqual(laws["mu"]["parameters"]["mu_s"],
                         {"value": 0.38, "std_err": 0.01, "identifiable": True})
        self.assertEqual(laws["mu"]["parameters"].keys(), {"mu_s", "mu_m", "I_0"})
        self.assertEqual(self.catalog.fit_laws(99), {})

    def test_csv_round_trips_the_values(self):
        rows = self.catalog.rows("bulk", order_by="run_id")
        text = io.StringIO()
        chuteflow_catalog.write_csv(rows, text)
        lines = text.getvalue().splitlines()
        self.assertEqual(len(lines), 1 + len(rows))
        header = lines[0].split(",")
        self.assertEqual(header[:3], ["run_id", "flow_run_id", "settle_run_id"])
        mu = lines[3].split(",")[header.index("mu")]
        self.assertEqual(float(mu), rows[2]["mu"])

    def test_the_command_line_prints_csv(self):
        script = os.path.join(os.path.dirname(chuteflow_catalog.__file__), "chuteflow_catalog.py")
        out = subprocess.run([sys.executable, script, CATALOG, "predictions", "--where",
                              "theta_deg >= 28"], capture_output=True, text=True, check=True)
        self.assertEqual(len(out.stdout.splitlines()), 3)

    def test_bad_input_names_what_is_wrong(self):
        with self.assertRaisesRegex(CatalogError, "no view 'bulks'; the views are"):
            self.catalog.rows("bulks")
        with self.assertRaisesRegex(CatalogError, "no such column: theta"):
            self.catalog.rows("bulk", "theta = 30")
        with tempfile.NamedTemporaryFile(suffix=".db") as other:
            other.write(b"not a database" * 100)
            other.flush()
            with self.assertRaisesRegex(CatalogError, "cannot be read as a catalog"):
                Catalog(other.name)
        with self.assertRaisesRegex(CatalogError, "cannot be read"):
            Catalog("/nonexistent/chuteflow.db")


if __name__ == "__main__":
    unittest.main()
