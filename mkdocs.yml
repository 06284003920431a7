# The documentation site: `make docs` (mkdocs build --strict into site/, not committed).
site_name: study
site_description: Multi-objective design of the double five-bar planting mechanism of a rapeseed transplanter
repo_name: study
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: false
            show_root_full_path: true
            members_order: source
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - User guide:
      - Design your own machine: own-machine.md
      - Model and nomenclature: model.md
      - Configuration: configuration.md
      - Results and their columns: results.md
      - Method: method.md
      - Comparison: comparison.md
      - Explorer: explorer.md
      - Workshop sheet: sheet.md
      - Performance: performance.md
      - Glossary: glossary.md
  - Developer guide:
      - Architecture: architecture.md
      - Decisions: decisions.md
  - API reference:
      - Overview: api/index.md
      # api pages
      - study: api/study.md
      - study.errors: api/study.errors.md
      - study.model:
          - study.model: api/study.model.md
          - study.model.columns: api/study.model.columns.md
          - study.model.compiled: api/study.model.compiled.md
          - study.model.dynamics: api/study.model.dynamics.md
          - study.model.hole: api/study.model.hole.md
          - study.model.kernel: api/study.model.kernel.md
          - study.model.kernel_dynamics: api/study.model.kernel_dynamics.md
          - study.model.kernel_spacing: api/study.model.kernel_spacing.md
          - study.model.kinematics: api/study.model.kinematics.md
          - study.model.metrics: api/study.model.metrics.md
          - study.model.records: api/study.model.records.md
          - study.model.refine: api/study.model.refine.md
          - study.model.rules: api/study.model.rules.md
          - study.model.units: api/study.model.units.md
      - study.inputs:
          - study.inputs: api/study.inputs.md
          - study.inputs.config: api/study.inputs.config.md
          - study.inputs.designs: api/study.inputs.designs.md
          - study.inputs.keys: api/study.inputs.keys.md
          - study.inputs.loading: api/study.inputs.loading.md
          - study.inputs.schema: api/study.inputs.schema.md
          - study.inputs.sheet_settings: api/study.inputs.sheet_settings.md
          - study.inputs.validation: api/study.inputs.validation.md
      - study.figures:
          - study.figures: api/study.figures.md
          - study.figures.compare_plots: api/study.figures.compare_plots.md
          - study.figures.drawing: api/study.figures.drawing.md
          - study.figures.plots: api/study.figures.plots.md
          - study.figures.web: api/study.figures.web.md
      - study.search:
          - study.search: api/study.search.md
          - study.search.baseline: api/study.search.baseline.md
          - study.search.de: api/study.search.de.md
          - study.search.hybrid: api/study.search.hybrid.md
          - study.search.indicators: api/study.search.indicators.md
          - study.search.operators: api/study.search.operators.md
          - study.search.pareto: api/study.search.pareto.md
          - study.search.phases: api/study.search.phases.md
          - study.search.problem: api/study.search.problem.md
          - study.search.reach: api/study.search.reach.md
          - study.search.retune: api/study.search.retune.md
      - study.results:
          - study.results: api/study.results.md
          - study.results.decide: api/study.results.decide.md
          - study.results.fronts: api/study.results.fronts.md
          - study.results.identity: api/study.results.identity.md
          - study.results.layout: api/study.results.layout.md
          - study.results.rows: api/study.results.rows.md
          - study.results.store: api/study.results.store.md
      - study.experiments:
          - study.experiments: api/study.experiments.md
          - study.experiments.bench: api/study.experiments.bench.md
          - study.experiments.campaign: api/study.experiments.campaign.md
          - study.experiments.compare: api/study.experiments.compare.md
          - study.experiments.compare_peers: api/study.experiments.compare_peers.md
          - study.experiments.compare_stats: api/study.experiments.compare_stats.md
          - study.experiments.compare_time: api/study.experiments.compare_time.md
          - study.experiments.manufacture: api/study.experiments.manufacture.md
          - study.experiments.questions: api/study.experiments.questions.md
          - study.experiments.sensitivity: api/study.experiments.sensitivity.md
          - study.experiments.spacing: api/study.experiments.spacing.md
          - study.experiments.tasks: api/study.experiments.tasks.md
      - study.documents:
          - study.documents: api/study.documents.md
          - study.documents.markdown: api/study.documents.markdown.md
          - study.documents.report: api/study.documents.report.md
          - study.documents.report_data: api/study.documents.report_data.md
          - study.documents.reproduce: api/study.documents.reproduce.md
          - study.documents.sections:
              - study.documents.sections: api/study.documents.sections.md
              - study.documents.sections.compare: api/study.documents.sections.compare.md
              - study.documents.sections.convergence: api/study.documents.sections.convergence.md
              - study.documents.sections.designs_compared: api/study.documents.sections.designs_compared.md
              - study.documents.sections.fronts: api/study.documents.sections.fronts.md
              - study.documents.sections.kinetostatics: api/study.documents.sections.kinetostatics.md
              - study.documents.sections.paper_figures: api/study.documents.sections.paper_figures.md
              - study.documents.sections.questions: api/study.documents.sections.questions.md
              - study.documents.sections.reproduction: api/study.documents.sections.reproduction.md
              - study.documents.sections.sensitivity: api/study.documents.sections.sensitivity.md
              - study.documents.sections.spacing: api/study.documents.sections.spacing.md
              - study.documents.sections.summary: api/study.documents.sections.summary.md
          - study.documents.sheet: api/study.documents.sheet.md
      - study.app:
          - study.app: api/study.app.md
          - study.app.cli:
              - study.app.cli: api/study.app.cli.md
              - study.app.cli.bench: api/study.app.cli.bench.md
              - study.app.cli.choose: api/study.app.cli.choose.md
              - study.app.cli.compare: api/study.app.cli.compare.md
              - study.app.cli.evaluate: api/study.app.cli.evaluate.md
              - study.app.cli.explore: api/study.app.cli.explore.md
              - study.app.cli.options: api/study.app.cli.options.md
              - study.app.cli.pareto: api/study.app.cli.pareto.md
              - study.app.cli.questions: api/study.app.cli.questions.md
              - study.app.cli.report: api/study.app.cli.report.md
              - study.app.cli.reproduce: api/study.app.cli.reproduce.md
              - study.app.cli.retune: api/study.app.cli.retune.md
              - study.app.cli.sensitivity: api/study.app.cli.sensitivity.md
              - study.app.cli.sheet: api/study.app.cli.sheet.md
              - study.app.cli.spacing: api/study.app.cli.spacing.md
          - study.app.explorer:
              - study.app.explorer: api/study.app.explorer.md
              - study.app.explorer.callbacks: api/study.app.explorer.callbacks.md
              - study.app.explorer.design: api/study.app.explorer.design.md
              - study.app.explorer.fronts: api/study.app.explorer.fronts.md
              - study.app.explorer.layout: api/study.app.explorer.layout.md
              - study.app.explorer.panel: api/study.app.explorer.panel.md
              - study.app.explorer.screenshot: api/study.app.explorer.screenshot.md
              - study.app.explorer.server: api/study.app.explorer.server.md
      # /api pages
