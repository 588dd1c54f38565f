"""fmpy's side of the `mfde simulate` comparison in docs/IMPORTER.md: simulate an FMU
for 5 s at a 1 ms output interval, all outputs, and write fmpy's CSV.

    python3 benches/peers/fmpy_csv.py target/fmu/Vehicle5Dof.fmu out.csv
"""
import sys

import fmpy
import fmpy.util

fmu, csv = sys.argv[1], sys.argv[2]
result = fmpy.simulate_fmu(fmu, stop_time=5.0, output_interval=1e-3)
fmpy.util.write_csv(csv, result)
