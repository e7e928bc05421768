format: jb-book
root: book/intro
parts:
  - caption: The paper, section by section
    chapters:
      - file: notebooks/01_introduction
      - file: notebooks/02_quantum_essentials
      - file: notebooks/03_framework
      - file: notebooks/04_case_one_dof
      - file: notebooks/05_case_two_dof
      - file: notebooks/06_case_dual_arm
      - file: notebooks/07_comparative_performance
        sections:
          - file: notebooks/07b_simulator_performance
      - file: notebooks/08_hardware
      - file: notebooks/09_reproduction_report
  - caption: Beyond the paper
    chapters:
      - file: notebooks/10_coherent_oracle
      - file: notebooks/11_qml_oracle
      - file: notebooks/12_spatial_arm
  - caption: Using this repository
    chapters:
      - file: book/reproducing
      - file: book/api
        sections:   # one page per subpackage (top-level modules grouped as problem and tools)
          - file: book/api/problem
          - file: book/api/search
          - file: book/api/surrogate
          - file: book/api/coherent
          - file: book/api/classical
          - file: book/api/comparison
          - file: book/api/hardware
          - file: book/api/spatial
          - file: book/api/tools
      - file: book/bibliography
