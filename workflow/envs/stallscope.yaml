# Conda environment for users who run `snakemake --use-conda`; installs the stallscope package itself.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python>=3.11
  - pip
  - numpy
  - scipy
  - pandas
  - h5py
  - matplotlib
  - pip:
      - control>=0.10
      - -e ../..
