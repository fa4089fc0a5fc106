# Thin wrapper: every target forwards to tasks.py, which makes its own .venv.
PYTHON ?= python3

.PHONY: book test lab bench clean
book:
	$(PYTHON) tasks.py book
test:
	$(PYTHON) tasks.py test
lab:
	$(PYTHON) tasks.py lab
bench:
	$(PYTHON) tasks.py bench
clean:
	$(PYTHON) tasks.py clean
