# uav-isac — the two set-up commands are `make figures` (main job) and `make test` (tests).
CARGO ?= cargo
export CARGO_TARGET_DIR ?= /var/tmp/uav-isac-target
BIN := $(CARGO_TARGET_DIR)/release/uav-isac
PROFILE ?= quick
# The quick profile's tables and figures are the committed record; other profiles go beside
# them so a smoke run never overwrites it. The paper's budget in bf16 (paper-bf16) is the
# paper-budget record, in results/paper and figures/paper like `paper`.
DIR_OF = $(if $(filter quick,$(PROFILE)),$(1),$(1)/$(patsubst paper-bf16,paper,$(PROFILE)))
RESULTS ?= $(call DIR_OF,results)
FIGURES ?= $(call DIR_OF,figures)
SWEEPS := gamma_th sigma_req upa users trajectories snapshot seeds kf_rand_readings any_k
# Sweeps of the quick record only (their trainings are not planned at the paper's budget).
QUICK_SWEEPS := mismatch mismatch_nominal
# The quick record's other sweeps, kept out of `make figures` for time: replications and
# held-out judgements (`make reproduce` reruns them too).
RECORD_SWEEPS := seeds_hard moonshot rsac_holdout rsac_lookahead seeds_holdout mild_accel search_budget
ALL_SWEEPS = $(SWEEPS) $(if $(filter quick,$(PROFILE)),$(QUICK_SWEEPS))

.PHONY: build test test-build lint test-unit test-slurm test-python test-verify test-sb3 figures sweeps bench bench-pytorch seeds-hard users-algorithm1 paper-record docs verify reproduce

build:
	$(CARGO) build --release --locked

# Tests run in release: the physics and the agents are numeric code, 10-50x slower unoptimised.
# The lints' check build (target/debug) and the tests' release build share no artifact and
# lock different directories, so they run side by side: on a cold cache the release build's
# critical path (polars, then the workspace) leaves a core idle that the lints use.
test:
	$(MAKE) --no-print-directory -j2 --output-sync=target lint test-build
	$(MAKE) --no-print-directory test-unit test-python test-slurm test-verify

# Three committed jobs of at most 20 core-seconds each, drawn by the commit (a different draw
# for every commit), rerun from their specifications and compared bit for bit with the record.
VERIFY_SEED ?= $(shell git rev-parse --short=8 HEAD 2>/dev/null | sed 's/^/0x/')
test-verify: build
	$(BIN) verify --results results --sample 3 --budget-s 20 --seed $$(( $(or $(VERIFY_SEED),0) ))

test-build:
	$(CARGO) test --release --locked --no-run

# Formatting and lints, warnings as errors (rustfmt and clippy; installed by rustup when absent).
lint:
	@command -v cargo-clippy >/dev/null && command -v rustfmt >/dev/null || rustup component add clippy rustfmt
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings

# tests/integration/isa.rs runs the binary under qemu as an AVX2 CPU (Debian's qemu-user, installed here
# when apt-get can; without it that test skips, saying why).
test-unit:
	@command -v qemu-x86_64 >/dev/null || { apt-get update -qq && apt-get install -y -qq qemu-user; } >/dev/null 2>&1 || echo "qemu-user not installed: tests/integration/isa.rs will skip"
	$(CARGO) test --release --locked

# The Python package (python/): its own virtual environment, the package built by maturin into
# it (sharing this build directory), then pytest with Gymnasium's checker and the CLI replays.
VENV ?= /var/tmp/uav-isac-venv
test-python: build
	test -x $(VENV)/bin/python || python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check maturin gymnasium numpy polars pytest
	$(VENV)/bin/pip install -q --disable-pip-version-check ./python
	UAV_ISAC_BIN=$(BIN) $(VENV)/bin/python -m pytest -q python/tests

# Stable-Baselines3 (PPO and SAC) training on the environment, in a virtual environment of its
# own: SB3 pulls in PyTorch (several GB from the package index), so `make test` leaves it out.
VENV_SB3 ?= /var/tmp/uav-isac-sb3-venv
test-sb3: build
	test -x $(VENV_SB3)/bin/python || python3 -m venv $(VENV_SB3)
	$(VENV_SB3)/bin/pip install -q --disable-pip-version-check maturin gymnasium numpy polars pytest stable-baselines3 moviepy
	$(VENV_SB3)/bin/pip install -q --disable-pip-version-check ./python
	UAV_ISAC_BIN=$(BIN) $(VENV_SB3)/bin/python -m pytest -q python/tests/test_sb3.py python/tests/test_env.py::test_record_video_writes_a_video_or_says_what_it_needs

# Live single-node Slurm (installs slurm-wlm and munge when absent; skips, saying why, where it
# cannot): array submission, byte-identical tables, scancel --signal=TERM and resume.
test-slurm: build
	tests/slurm/test.sh $(BIN)

# Every figure family's sweep at $(PROFILE); resumable (rerun to continue after an interruption).
# On a clone of the committed record every job is done: this only checks and re-merges.
sweeps: build
	$(BIN) sweep $(ALL_SWEEPS:%=sweeps/%.yaml) --profile $(PROFILE) --results $(RESULTS)

figures: sweeps
	$(BIN) figures --results $(RESULTS) --out $(FIGURES)
	$(if $(filter quick,$(PROFILE)),$(BIN) docs --results $(RESULTS))

# Rerun a few committed jobs of the quick record, drawn at random among those that cost at most
# a minute of one core, and compare them bit for bit with the record (SEED picks the draw).
SEED ?= 0
verify: build
	$(BIN) verify --results results --sample 5 --budget-s 60 --seed $(SEED)

# The whole quick record from scratch into $(REPRODUCE), then every merged table compared with
# the committed one. The committed jobs' `cost_s` sum to ≈ 27 core-hours for SWEEPS and
# QUICK_SWEEPS (9 the mismatch sweep's) and ≈ 12 for RECORD_SWEEPS, measured beside other work.
REPRODUCE ?= results/reproduce
reproduce: build
	$(BIN) sweep $(SWEEPS:%=sweeps/%.yaml) $(QUICK_SWEEPS:%=sweeps/%.yaml) $(RECORD_SWEEPS:%=sweeps/%.yaml) --profile quick --results $(REPRODUCE)
	$(BIN) verify --results results --against $(REPRODUCE)

# The generated tables of README.md and docs/ (REPRODUCTION, LEARNING, MODEL), from the committed results
# (tests/integration/docs.rs fails when they disagree).
docs: build
	$(BIN) docs --results results

# Five training seeds at sigma_req = 0.1 m and K = 15 (about 80 minutes on one core at quick);
# kept out of `make figures` for time, its tables go beside the others.
seeds-hard: build
	$(BIN) sweep sweeps/seeds_hard.yaml --profile $(PROFILE) --results $(RESULTS)

# The users sweep with SAC exactly as Algorithm 1 ([256, 256], configs/sac_paper.yaml) beside
# KF-RAND and KF-GREEDY: the K claim for the paper's own method (about 45 core-minutes per
# training at paper-bf16, measured); kept out of `make figures` for time.
users-algorithm1: build
	$(BIN) sweep sweeps/users_algorithm1.yaml --profile $(PROFILE) --results $(RESULTS)

# The paper-budget record (docs/REPRODUCTION.md, "The record at the paper's budget"): every
# sweep of `make figures`, the hard-point replications and Algorithm 1's users sweep, into
# results/paper and figures/paper; resumable. PAPER_PROFILE=paper for the same protocol in f32.
PAPER_PROFILE ?= paper-bf16
paper-record:
	$(MAKE) figures seeds-hard users-algorithm1 PROFILE=$(PAPER_PROFILE)

bench: build
	$(BIN) bench env
	$(BIN) bench train
	$(BIN) bench checkpoint --dir $(CARGO_TARGET_DIR)

# The same SAC update in PyTorch, f32 and bf16 autocast, one thread (the README's comparison;
# uses the SB3 environment's PyTorch).
bench-pytorch:
	test -x $(VENV_SB3)/bin/python || $(MAKE) test-sb3
	$(VENV_SB3)/bin/python bench/pytorch_sac_update.py --hidden 256
	$(VENV_SB3)/bin/python bench/pytorch_sac_update.py --hidden 256 --bf16
