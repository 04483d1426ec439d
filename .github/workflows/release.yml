# Release: abi3 wheels (CPython >= 3.10) for every platform below and the sdist,
# each wheel installed and tested on a machine of its own platform, then published
# to PyPI on a version tag (trusted publishing). The local gate is .ci/run, which
# builds and tests the Linux x86_64 wheel and the sdist in fresh environments.
name: release

on:
  push:
    tags: ["v*"]
  workflow_dispatch:

permissions:
  contents: read

env:
  # the tests every built wheel runs (the whole suite needs the repository's docs
  # and benches; these need only the installed package and the tests folder)
  WHEEL_TESTS: >-
    tests/test_bit_identity.py tests/test_against_reference.py tests/test_scenario.py
    tests/test_metrics.py tests/test_loop.py

jobs:
  linux:
    name: manylinux ${{ matrix.target }}
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          - { target: x86_64, runner: ubuntu-24.04 }
          - { target: aarch64, runner: ubuntu-24.04-arm }
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with: { python-version: "3.12" }
      - name: Build wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist
          manylinux: "2_28"
      - name: Test the wheel
        run: |
          python -m pip install dist/*.whl pytest hypothesis pandas
          python -m pytest -q ${{ env.WHEEL_TESTS }}
      - uses: actions/upload-artifact@v6
        with: { name: "wheels-manylinux-${{ matrix.target }}", path: dist }

  musllinux:
    name: musllinux ${{ matrix.target }}
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          - { target: x86_64, runner: ubuntu-24.04 }
          - { target: aarch64, runner: ubuntu-24.04-arm }
    steps:
      - uses: actions/checkout@v6
      - name: Build wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist
          manylinux: musllinux_1_2
      - name: Test the wheel on Alpine
        run: |
          docker run --rm -v "$PWD:/io" -w /io python:3.12-alpine sh -c '
            apk add --no-cache build-base gfortran openblas-dev &&
            python -m pip install dist/*.whl pytest hypothesis &&
            python -m pytest -q ${{ env.WHEEL_TESTS }}'
      - uses: actions/upload-artifact@v6
        with: { name: "wheels-musllinux-${{ matrix.target }}", path: dist }

  macos:
    name: macOS ${{ matrix.target }}
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        include:
          - { target: x86_64, runner: macos-13 }
          - { target: aarch64, runner: macos-14 }
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with: { python-version: "3.12" }
      - name: Build wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist
      - name: Test the wheel
        run: |
          python -m pip install dist/*.whl pytest hypothesis pandas
          python -m pytest -q ${{ env.WHEEL_TESTS }}
      - uses: actions/upload-artifact@v6
        with: { name: "wheels-macos-${{ matrix.target }}", path: dist }

  windows:
    name: Windows x64
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with: { python-version: "3.12", architecture: x64 }
      - name: Build wheel
        uses: PyO3/maturin-action@v1
        with:
          target: x64
          args: --release --out dist
      - name: Test the wheel
        shell: bash
        run: |
          python -m pip install dist/*.whl pytest hypothesis pandas
          python -m pytest -q ${{ env.WHEEL_TESTS }}
      - uses: actions/upload-artifact@v6
        with: { name: "wheels-windows-x64", path: dist }

  sdist:
    name: sdist
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with: { python-version: "3.12" }
      - name: Build sdist
        uses: PyO3/maturin-action@v1
        with:
          command: sdist
          args: --out dist
      - name: Test the sdist (built from source with the runner's Rust)
        run: |
          python -m pip install dist/*.tar.gz pytest hypothesis pandas
          python -m pytest -q ${{ env.WHEEL_TESTS }}
      - uses: actions/upload-artifact@v6
        with: { name: sdist, path: dist }

  publish:
    name: publish to PyPI
    runs-on: ubuntu-24.04
    if: startsWith(github.ref, 'refs/tags/v')
    needs: [linux, musllinux, macos, windows, sdist]
    environment: pypi
    permissions:
      id-token: write
      attestations: write
    steps:
      - uses: actions/download-artifact@v7
        with: { path: dist, merge-multiple: true }
      - uses: actions/attest-build-provenance@v3
        with: { subject-path: "dist/*" }
      - uses: pypa/gh-action-pypi-publish@release/v1
