# syntax=docker/dockerfile:1
# mesoshock-server container image. Build from the repository root:
#   docker build -f deploy/Dockerfile -t mesoshock:0.1.0 .
# Stage "build" compiles the project with its own bootstrap and makes the Debian package;
# the runtime stage installs that package on debian:12-slim, so the image carries exactly the
# runtime libraries of the package's Depends (computed by dpkg-shlibdeps), nothing to build.
# Run (see docs/deploy.md):
#   docker run -d --name mesoshock -p 127.0.0.1:50051:50051 -v mesoshock-data:/var/lib/mesoshock \
#     -e MESOSHOCK_INSECURE_ALLOW_REMOTE=true mesoshock:0.1.0

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
# The bootstrap first and alone, so that its layer is cached across source changes.
COPY deploy/bootstrap.sh /src/deploy/bootstrap.sh
RUN /src/deploy/bootstrap.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DMESOSHOCK_BUILD_TESTS=OFF -DMESOSHOCK_BUILD_BENCH=OFF \
 && cmake --build /build \
 && cd /build && cpack -G DEB \
 && mv /build/mesoshock_*.deb /mesoshock.deb

FROM debian:12-slim
# A fixed uid/gid, so that volumes and Kubernetes' runAsUser/fsGroup can name it. The
# package's postinst finds the user present and keeps it.
ARG MESOSHOCK_UID=10001
RUN groupadd --gid "${MESOSHOCK_UID}" mesoshock \
 && useradd --uid "${MESOSHOCK_UID}" --gid mesoshock --home-dir /var/lib/mesoshock \
        --no-create-home --shell /usr/sbin/nologin mesoshock
COPY --from=build /mesoshock.deb /tmp/mesoshock.deb
# sqlite3: for mesoshock-backup inside the container (docker exec ... mesoshock-backup DIR).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        /tmp/mesoshock.deb sqlite3 \
 && rm -rf /var/lib/apt/lists/* /tmp/mesoshock.deb

# Settings through the environment (they win over /etc/mesoshock/server.conf). A non-loopback
# address is refused unless TLS and a token are given (MESOSHOCK_TLS_CERT, MESOSHOCK_TLS_KEY,
# MESOSHOCK_TOKEN_FILE, from mounted secrets) or MESOSHOCK_INSECURE_ALLOW_REMOTE=true is set:
# the container stops with exit status 2 and says so.
ENV MESOSHOCK_LISTEN=0.0.0.0:50051 \
    MESOSHOCK_DATA_DIR=/var/lib/mesoshock
USER ${MESOSHOCK_UID}:${MESOSHOCK_UID}
WORKDIR /var/lib/mesoshock
VOLUME /var/lib/mesoshock
EXPOSE 50051
# SIGTERM: the server requeues running jobs and exits 0 within seconds, inside docker stop's
# default 10 s. With MESOSHOCK_ON_SHUTDOWN=finish use docker stop -t <seconds>.
STOPSIGNAL SIGTERM
# A real API call through the client (token from MESOSHOCK_TOKEN_FILE, as the server reads it).
HEALTHCHECK --interval=30s --timeout=15s --start-period=20s --retries=3 \
    CMD ["/usr/libexec/mesoshock/mesoshock-healthcheck"]
ENTRYPOINT ["/usr/sbin/mesoshock-server"]
CMD ["--config", "/etc/mesoshock/server.conf"]
