# The two commands of the README's quick start, and a few conveniences.
# Both `demo` and `test` install what is missing first (scripts/install-deps.sh).

.PHONY: deps demo test bench lint goldens

deps:
	./scripts/install-deps.sh

# Renders the built-in scenes (the textbook's figures) into out/.
demo: deps
	cargo run --release -- demo --out out

# Doc, unit and integration tests, headless, with the Vulkan validation layer required (a
# missing layer is an error, not a silent pass); the
# benches are compiled (not run) so they cannot rot.
test: deps
	ASHLAR_VALIDATION=1 cargo test --doc
	cargo bench --no-run
	ASHLAR_VALIDATION=1 cargo test --lib --bins --tests

bench: deps
	cargo bench

lint:
	cargo fmt --all -- --check
	cargo clippy --all-targets -- -D warnings

# Rewrites the golden images under tests/golden/ from the current renderer (review the diff!).
goldens: deps
	ASHLAR_UPDATE_GOLDENS=1 cargo test --test demo
