# The cinet binary in a small image, for the cluster jobs beside this file.
#     docker build -f deploy/Dockerfile -t cinet .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release -p cinet-cli --bin cinet

FROM debian:bookworm-slim
COPY --from=build /src/target/release/cinet /usr/local/bin/cinet
ENTRYPOINT ["cinet"]
