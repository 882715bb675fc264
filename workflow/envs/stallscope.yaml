# Conda environment for users who run `snakemake --use-conda`; installs the stallscope package itself.
# Pinned the same way as `make`: conda gives the interpreter (the version requirements.lock was made with) and
# pip; pip installs stallscope with the exact versions of requirements.lock as constraints (refresh: `make lock`).
# Relative paths: conda resolves them against this file's folder, and Snakemake's copy of it in
# .snakemake/conda/ is as deep below the repository root, so ../.. is the repository in both cases.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11.7
  - pip
  - pip:
      - -c ../../requirements.lock
      - -e ../..
