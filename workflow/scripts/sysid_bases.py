"""Snakemake script: Figs. D.1 and D.2 (monomial vs Chebyshev bases) and measured SK conditioning."""
import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821

import pandas as pd  # noqa: E402

from analysis.report.io import save_figure, write_table  # noqa: E402
from analysis.sysid.campaign import basis_conditioning  # noqa: E402
from analysis.sysid.figures import fig_D_1, fig_D_2  # noqa: E402

cfg = snakemake.params.bases  # noqa: F821
orders = cfg.get("orders", [2, 4, 6, 8, 10, 12, 14, 16])
cond = basis_conditioning(orders, seed=cfg.get("seed", 7), decades=cfg.get("decades", 3.0))
rows = []
for b, (o, levy, worst, conv) in cond.items():
    for n, lv, wv, c in zip(o, levy, worst, conv):
        rows.append({"basis": b, "order": n, "levy_condition": lv, "worst_sk_condition": wv, "sk_iterations": c})
df = pd.DataFrame(rows)
print(df.to_string(), file=sys.stderr)
write_table(df, snakemake.output.data, markdown=False)  # noqa: F821
save_figure(fig_D_1(cfg.get("max_degree", 8)), snakemake.output.d1)  # noqa: F821
save_figure(fig_D_2(cfg.get("max_degree", 8), {b: v[:3] for b, v in cond.items()}), snakemake.output.d2)  # noqa: F821
