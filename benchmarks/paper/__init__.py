"""``bench paper``: the paper's Table 1 reproduced (``table1``), with the paper's numbers (``table1.json``)."""
