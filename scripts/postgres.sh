#!/usr/bin/env bash
# A throwaway PostgreSQL server for the multi-writer tests (tests/optimize/test_postgres.py).
#
#   scripts/postgres.sh install        install Debian's postgresql if no pg_ctl is found (idempotent, fast)
#   scripts/postgres.sh start PORT     initdb a fresh cluster in a new temp folder, start it on 127.0.0.1:PORT;
#                                      prints PGDIR=<folder> and URL=<SQLAlchemy URL> on stdout
#   scripts/postgres.sh stop PGDIR     stop that server and delete its folder
#
# PostgreSQL refuses to run as root: as root the server runs as the 'postgres' user (runuser).
set -euo pipefail

pg_bin() {
    local found
    found=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1 || true)
    if [ -n "$found" ] && [ -x "$found/pg_ctl" ]; then echo "$found"; return; fi
    if command -v pg_ctl >/dev/null 2>&1; then dirname "$(command -v pg_ctl)"; return; fi
    return 1
}

as_server_user() {
    if [ "$(id -u)" = 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

install() {
    if pg_bin >/dev/null; then return 0; fi
    if [ "$(id -u)" != 0 ]; then
        echo "postgres.sh: no pg_ctl found and not root: install Debian's postgresql package" >&2
        return 1
    fi
    echo "postgres.sh: installing postgresql (apt-get)" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >&2
    apt-get install -y -qq --no-install-recommends postgresql >&2
    pg_bin >/dev/null
}

start() {
    local port=$1 bin dir
    bin=$(pg_bin) || { echo "postgres.sh: pg_ctl not found (run: scripts/postgres.sh install)" >&2; return 1; }
    dir=$(mktemp -d /tmp/pawjump-pg.XXXXXX)
    chmod 755 "$dir"
    [ "$(id -u)" = 0 ] && chown postgres: "$dir"
    as_server_user "$bin/initdb" -D "$dir/data" -U postgres --auth=trust -E UTF8 >"$dir/initdb.log" 2>&1 \
        || { cat "$dir/initdb.log" >&2; return 1; }
    as_server_user "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 \
        -o "-c listen_addresses=127.0.0.1 -p $port -k $dir -c fsync=off -c max_connections=100" start >&2 \
        || { cat "$dir/server.log" >&2; return 1; }
    echo "PGDIR=$dir"
    echo "URL=postgresql+psycopg://postgres@127.0.0.1:$port/postgres"
}

stop() {
    local dir=$1 bin
    bin=$(pg_bin) || return 0
    [ -d "$dir/data" ] && as_server_user "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null 2>&1 || true
    case "$dir" in /tmp/pawjump-pg.*) rm -rf "$dir" ;; esac
}

case "${1:-}" in
    install) install ;;
    start) start "${2:?port}" ;;
    stop) stop "${2:?PGDIR}" ;;
    *) echo "usage: $0 install | start PORT | stop PGDIR" >&2; exit 2 ;;
esac
