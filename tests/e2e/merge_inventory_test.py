#!/usr/bin/env python3
"""scripts/batch/merge_inventory.py: the per-plot tables merged into one."""
import csv
import io
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "batch",
                      "merge_inventory.py")
TREES_HEADER = "tree_id,x_m,y_m,dbh_cm,quality,quality_reason\n"
SUMMARY_HEADER = "area_m2,n_trees,stems_per_ha\n"


class MergeInventoryTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, text):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    def merge(self, plots):
        """plots: [(plot_id, trees text, summary text)] → (exit code, stderr, inventory rows, plot rows)."""
        args = [sys.executable, SCRIPT, "--inventory", os.path.join(self.dir.name, "inventory.csv"),
                "--plots", os.path.join(self.dir.name, "plots.csv")]
        for plot_id, trees, summary in plots:
            args += ["--plot", plot_id, self.write(plot_id + "_trees.csv", trees),
                     self.write(plot_id + "_summary.csv", summary)]
        r = subprocess.run(args, capture_output=True, text=True)
        tables = []
        for name in ("inventory.csv", "plots.csv"):
            path = os.path.join(self.dir.name, name)
            if not os.path.exists(path):
                tables.append(None)
                continue
            with open(path, newline="", encoding="utf-8") as f:
                text = f.read()
            sep = ";" if ";" in text.split("\n", 1)[0] else ","
            tables.append(list(csv.reader(io.StringIO(text), delimiter=sep)))
        return r.returncode, r.stderr, tables[0], tables[1]

    def test_rows_of_every_plot_with_plot_id_first_values_untouched(self):
        code, err, trees, plots = self.merge([
            ("north-01", TREES_HEADER + '1,0.5,1.25,20.10,ok,"5 of 5 slices, arc 200 deg"\n'
                         '2,3.0,-1.0,31.55,partial_arc,"arc 90 deg ""sparse"""\n', SUMMARY_HEADER + "400.0,2,50.0\n"),
            ("south-02", TREES_HEADER, SUMMARY_HEADER + "400.0,0,0.0\n"),  # a plot without trees
            ("east-03", TREES_HEADER + "1,-2.0,4.0,12.00,ok,\n", SUMMARY_HEADER + "225.0,1,44.4\n"),
        ])
        self.assertEqual(code, 0, err)
        self.assertEqual(trees[0], ["plot_id"] + TREES_HEADER.strip().split(","))
        self.assertEqual(trees[1:], [
            ["north-01", "1", "0.5", "1.25", "20.10", "ok", "5 of 5 slices, arc 200 deg"],
            ["north-01", "2", "3.0", "-1.0", "31.55", "partial_arc", 'arc 90 deg "sparse"'],
            ["east-03", "1", "-2.0", "4.0", "12.00", "ok", ""],
        ])
        self.assertEqual(plots, [["plot_id", "area_m2", "n_trees", "stems_per_ha"],
                                 ["north-01", "400.0", "2", "50.0"], ["south-02", "400.0", "0", "0.0"],
                                 ["east-03", "225.0", "1", "44.4"]])

    def test_decimal_comma_tables_keep_their_separator(self):
        header = TREES_HEADER.replace(",", ";")
        code, err, trees, plots = self.merge([
            ("a", header + "1;0,5;1,25;20,10;ok;\n", "area_m2;n_trees\n400,0;1\n"),
            ("b", header + "1;2,5;3,25;22,10;ok;\n", "area_m2;n_trees\n300,0;1\n")])
        self.assertEqual(code, 0, err)
        self.assertEqual(trees[1], ["a", "1", "0,5", "1,25", "20,10", "ok", ""])
        self.assertEqual([r[0] for r in plots[1:]], ["a", "b"])

    def test_inconsistent_tables_are_one_line_errors_and_write_nothing(self):
        cases = {
            "header differs": [("a", TREES_HEADER, SUMMARY_HEADER), ("b", "tree_id,x_m\n", SUMMARY_HEADER)],
            "given twice": [("a", TREES_HEADER, SUMMARY_HEADER), ("a", TREES_HEADER, SUMMARY_HEADER)],
            "line 2 has 3 fields": [("a", TREES_HEADER + "1,2,3\n", SUMMARY_HEADER)],
            "separator": [("a", TREES_HEADER, SUMMARY_HEADER),
                          ("b", TREES_HEADER.replace(",", ";"), SUMMARY_HEADER)],
            "empty": [("a", "", SUMMARY_HEADER)],
        }
        for problem, plots in cases.items():
            with self.subTest(problem=problem):
                code, err, trees, summaries = self.merge(plots)
                self.assertEqual(code, 1)
                self.assertIn(problem, err)
                self.assertTrue(err.startswith("merge_inventory: error: "), err)
                self.assertEqual(err.count("\n"), 1, err)
                self.assertIsNone(trees)
                self.assertIsNone(summaries)


if __name__ == "__main__":
    unittest.main()
