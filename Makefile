# Set-up and the two jobs of the README: `make paper` (solve the paper's example) and `make test`.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: paper test clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

paper: $(STAMP)
	$(VENV)/bin/dlcc solve models/puma_track.urdf.xacro tasks/puma_shoulder_origin.yaml --out out/puma_shoulder_origin

test: $(STAMP)
	$(VENV)/bin/python -m pytest

clean:
	rm -rf $(VENV) out dlcc_out
