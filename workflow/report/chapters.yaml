# Chapters of the campaign report, in page order (reports/index.html and `snakemake --report`).
# key: the chapter a catalog entry belongs to — taken from its id (fig_<key>_<n>, table_<key>_<n>) or from its
# `chapter:` field (entries without thesis numbering). title: the thesis's chapter/appendix title.
- key: "6"
  title: "Summary: thesis versus stallscope"
- key: "2"
  title: "Chapter 2: Experimental compression system"
- key: "3"
  title: "Chapter 3: Compression system model"
- key: "4"
  title: "Chapter 4: Experimental results, open loop"
- key: "5"
  title: "Chapter 5: Active control"
- key: "C"
  title: "Appendix C: Transfer functions"
- key: "D"
  title: "Appendix D: System identification"
- key: "E"
  title: "Appendix E: Parameter identification"
- key: campaign
  title: "The campaign: data quality and ground-truth recovery"
