# The documentation site: `make docs` builds it into build/site (nothing is fetched at build or
# view time: no web fonts, no external scripts).
site_name: shapekit
site_description: Geometric object modeling for Python with a C++ core
docs_dir: docs
site_dir: build/site
strict: true
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
extra:
  generator: false
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
  palette:
    scheme: default
    primary: blue grey

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            show_root_heading: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - What works: capabilities.md
  - The course texts: course-texts.md
  - Meshes:
      - The mesh: mesh.md
      - Files and topology: files.md
      - Meshes as graphs: graph.md
      - Polygons: polygons.md
      - Data structures and repair: structures.md
      - Processing and levels of detail: processing.md
      - Transforms: transforms.md
      - Exact geometry (CGAL): csg.md
      - Subdivision: subdivision.md
  - Queries and volumes:
      - Ray queries: rays.md
      - Volumes and level sets: volumes.md
      - Point clouds: pointcloud.md
  - Pictures:
      - Rendering: rendering.md
      - 2D raster: raster.md
      - Curves and surfaces: curves.md
      - Fractals: fractals.md
      - Animation: animation.md
      - Gallery: gallery.md
  - Tools:
      - Checked mode: checked.md
      - Interrupting long calls and progress: interrupts.md
      - Command line: cli.md
      - Batch processing: batch.md
      - Interoperability: interop.md
      - C++ use via CMake: cpp.md
      - Source layout and testing: development.md
  - Benchmarks: benchmarks.md
  - Licensing: license.md
  - Changes: changes.md
  - API reference:
      - shapekit: api/index.md
      - shapekit.animate: api/animate.md
      - shapekit.batch: api/batch.md
      - shapekit.checked: api/checked.md
      - shapekit.cli: api/cli.md
      - shapekit.csg: api/csg.md
      - shapekit.curves: api/curves.md
      - shapekit.errors: api/errors.md
      - shapekit.fractals: api/fractals.md
      - shapekit.graph: api/graph.md
      - shapekit.implicit: api/implicit.md
      - shapekit.interop: api/interop.md
      - shapekit.io: api/io.md
      - shapekit.mesh: api/mesh.md
      - shapekit.octree: api/octree.md
      - shapekit.pointcloud: api/pointcloud.md
      - shapekit.polygons: api/polygons.md
      - shapekit.primitives: api/primitives.md
      - shapekit.processing: api/processing.md
      - shapekit.raster: api/raster.md
      - shapekit.rays: api/rays.md
      - shapekit.rendering: api/rendering.md
      - shapekit.repair: api/repair.md
      - shapekit.structures: api/structures.md
      - shapekit.subdivision: api/subdivision.md
      - shapekit.surfaces: api/surfaces.md
      - shapekit.topology: api/topology.md
      - shapekit.transform: api/transform.md
      - shapekit.viewer: api/viewer.md
      - shapekit.volume: api/volume.md
      - shapekit.reference: api/reference.md
      - Type aliases: api/types.md
