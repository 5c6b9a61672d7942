# uav-isac — the two set-up commands are `make figures` (main job) and `make test` (tests).
CARGO ?= cargo
export CARGO_TARGET_DIR ?= /var/tmp/uav-isac-target
BIN := $(CARGO_TARGET_DIR)/release/uav-isac

.PHONY: build test figures bench clean-results

build:
	$(CARGO) build --release --locked

# Tests run in release: the physics and the agents are numeric code, 10-50x slower unoptimised.
test:
	$(CARGO) test --release --locked

figures: build
	@echo "The figure pipeline (sweep orchestrator and plots) is not built yet; see the open issues."
	@echo "What works today: $(BIN) evaluate --scheme kf-rand   (and: params, trace, bench env)"

bench: build
	$(BIN) bench env
