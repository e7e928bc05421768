# CI and the published book. The ci job runs exactly what CI runs on the project's own
# machine, `bash .ci/run` (lint, unit tests and doctests, every notebook under nbmake,
# the book built with -W, then the browser check of the built book), and uploads
# _build/html; on the default branch the deploy job publishes it to GitHub Pages. The
# weekly run catches bit rot of the pinned environment without any commit.
#
# The job runs in Debian 12 with Python 3.11 (the python:3.11-bookworm image): the
# Python and the platform environment.lock is compiled for (3.11, manylinux_2_36 =
# bookworm's glibc), and Debian's own chromium from apt for the browser check.
# tests/test_workflow.py keeps this file in step with .ci/run and the lock's Python.
name: book

on:
  push:
  pull_request:
  schedule:
    - cron: "17 4 * * 1"   # Mondays 04:17 UTC
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: book-${{ github.ref }}
  cancel-in-progress: true

jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    container:
      image: python:3.11-bookworm
    env:
      PIP_CACHE_DIR: /tmp/pip-cache
      PYTHON: python3.11
      CHROMIUM: /usr/bin/chromium
    steps:
      - uses: actions/checkout@v4
      - name: Restore the pip cache of this lock
        uses: actions/cache@v4
        with:
          path: /tmp/pip-cache
          key: pip-bookworm-py3.11-${{ hashFiles('environment.lock') }}
      - name: Install Debian's chromium for the browser check
        run: apt-get update && apt-get install -y --no-install-recommends chromium fonts-dejavu-core
      - name: CI
        run: bash .ci/run
      - name: Upload the book
        uses: actions/upload-pages-artifact@v3
        with:
          path: _build/html

  deploy:
    needs: ci
    if: github.event_name != 'pull_request' && github.ref == format('refs/heads/{0}', github.event.repository.default_branch)
    runs-on: ubuntu-latest
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - name: Deploy to GitHub Pages
        id: deployment
        uses: actions/deploy-pages@v4
