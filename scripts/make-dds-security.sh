#!/usr/bin/env bash
# Makes a DDS Security keystore for a cotrans team (docs/transport.md, "Secure mode"): a test
# identity CA and permissions CA, one identity (certificate + private key) per process, the
# governance document and one permissions document per identity, both S/MIME-signed by the
# permissions CA. The layout is SROS2's (`ros2 security create_keystore` / `create_enclave`):
#
#   KEYSTORE/public/{identity_ca,permissions_ca}.cert.pem     the two CA certificates
#   KEYSTORE/private/{identity_ca,permissions_ca}.key.pem     their keys (keep these offline)
#   KEYSTORE/enclaves/governance.{xml,p7s}                    domain and topic rules
#   KEYSTORE/enclaves/cotrans/<name>/                         one enclave per process:
#       cert.pem key.pem identity_ca.cert.pem permissions_ca.cert.pem governance.p7s
#       permissions.xml permissions.p7s
#
# Enclaves: cotrans/plant, cotrans/agent_1 .. cotrans/agent_N, and cotrans/monitor (subscribes
# to every team topic and publishes only goals: the `ros2 topic echo` of a secure team, and the
# `ros2 topic pub /cotrans/goal` of its operator; docs/transport.md, "ROS 2 out of the box").
#
# Usage: make-dds-security.sh [--agents N] [--domains MIN-MAX] [--days D] [--org NAME] KEYSTORE
#   --agents N       agents of the team (default 3, the paper's)
#   --domains A-B    DDS domain ids the governance and permissions allow (default 0-230;
#                    Cyclone's governance parser takes no id above 230)
#   --days D         validity of every certificate and permission grant (default 3650)
#   --org NAME       O= of every subject (default cotrans); a second keystore with another
#                    name is "another organization" for the tests
# KEYSTORE must not exist yet or be empty (nothing is overwritten). Exit 2 on bad arguments.
set -euo pipefail

agents=3
domains="0-230"
days=3650
org="cotrans"
usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2
  exit 2
}
die() {
  echo "make-dds-security: $*" >&2
  exit 2
}
ks=""
while [ $# -gt 0 ]; do
  case "$1" in
    --agents) [ $# -ge 2 ] || die "--agents: a number expected"; agents=$2; shift 2 ;;
    --domains) [ $# -ge 2 ] || die "--domains: MIN-MAX expected"; domains=$2; shift 2 ;;
    --days) [ $# -ge 2 ] || die "--days: a number expected"; days=$2; shift 2 ;;
    --org) [ $# -ge 2 ] || die "--org: a name expected"; org=$2; shift 2 ;;
    -h | --help) usage ;;
    -*) die "unknown option $1" ;;
    *) [ -z "$ks" ] || die "one KEYSTORE expected, got '$ks' and '$1'"; ks=$1; shift ;;
  esac
done
[ -n "$ks" ] || usage
[[ "$agents" =~ ^[1-9][0-9]{0,2}$ ]] || die "--agents: 1..999 expected, got '$agents'"
[[ "$days" =~ ^[1-9][0-9]{0,4}$ ]] || die "--days: a positive number of days expected, got '$days'"
[[ "$domains" =~ ^([0-9]{1,3})-([0-9]{1,3})$ ]] || die "--domains: MIN-MAX expected, got '$domains'"
dmin=${BASH_REMATCH[1]}
dmax=${BASH_REMATCH[2]}
[ "$dmin" -le "$dmax" ] && [ "$dmax" -le 230 ] || die "--domains: 0 <= MIN <= MAX <= 230 expected"
[[ "$org" =~ ^[A-Za-z0-9_.-]+$ ]] || die "--org: letters, digits, _ . - expected, got '$org'"
command -v openssl >/dev/null || die "openssl not found (scripts/install-deps.sh installs it)"
if [ -e "$ks" ] && [ -n "$(ls -A "$ks" 2>/dev/null)" ]; then
  die "$ks exists and is not empty; choose a new directory"
fi

mkdir -p "$ks/public" "$ks/private" "$ks/enclaves/cotrans"
chmod 700 "$ks/private"
ks=$(cd "$ks" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# validity of the permission grants (UTC): from a day back (clocks of other machines may lag)
not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

# ---- the two certificate authorities (EC prime256v1, SHA-256, as SROS2) ----
cat >"$tmp/ca.ext" <<'EOF'
basicConstraints = critical, CA:TRUE
keyUsage = critical, digitalSignature, keyCertSign, cRLSign
subjectKeyIdentifier = hash
EOF
cat >"$tmp/leaf.ext" <<'EOF'
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
make_ca() { # name CN
  openssl ecparam -name prime256v1 -genkey -noout -out "$ks/private/$1.key.pem" 2>/dev/null
  chmod 600 "$ks/private/$1.key.pem"
  openssl req -new -x509 -sha256 -days "$days" -key "$ks/private/$1.key.pem" \
    -subj "/O=$org/CN=$2" -extensions v3_ca -config <(printf '[req]\ndistinguished_name=dn\n[dn]\n[v3_ca]\n'; cat "$tmp/ca.ext") \
    -out "$ks/public/$1.cert.pem"
}
make_ca identity_ca "$org identity CA"
make_ca permissions_ca "$org permissions CA"

sign() { # in.xml out.p7s: S/MIME, signed by the permissions CA (what Cyclone and SROS2 read)
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ks/public/permissions_ca.cert.pem" \
    -inkey "$ks/private/permissions_ca.key.pem"
}

domains_xml="<domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"

# ---- governance: who may join, what is protected ----
cat >"$ks/enclaves/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains_xml
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>rt/cotrans/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$ks/enclaves/governance.xml" "$ks/enclaves/governance.p7s"

topics_xml() { # topic...
  [ $# -gt 0 ] || return 0
  printf '<topics>'
  for t in "$@"; do printf '<topic>rt/cotrans/%s</topic>' "$t"; done
  printf '</topics>'
}

# ---- one enclave: identity certificate + key, permissions ----
make_enclave() { # name "publish topics" "subscribe topics"
  local name=$1 dir="$ks/enclaves/cotrans/$1"
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem" 2>/dev/null
  chmod 600 "$dir/key.pem"
  openssl req -new -sha256 -key "$dir/key.pem" -subj "/CN=$name/O=$org" -out "$tmp/$name.csr"
  openssl x509 -req -sha256 -days "$days" -in "$tmp/$name.csr" -CA "$ks/public/identity_ca.cert.pem" \
    -CAkey "$ks/private/identity_ca.key.pem" -CAcreateserial -CAserial "$tmp/identity_ca.srl" \
    -extfile "$tmp/leaf.ext" -out "$dir/cert.pem" 2>/dev/null
  cp "$ks/public/identity_ca.cert.pem" "$ks/public/permissions_ca.cert.pem" "$dir/"
  cp "$ks/enclaves/governance.p7s" "$dir/governance.p7s"
  local pub sub
  # shellcheck disable=SC2086
  pub=$(topics_xml $2)
  # shellcheck disable=SC2086
  sub=$(topics_xml $3)
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="cotrans_$name">
      <subject_name>CN=$name,O=$org</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        $domains_xml
EOF
    [ -z "$pub" ] || printf '        <publish>%s</publish>\n' "$pub"
    [ -z "$sub" ] || printf '        <subscribe>%s</subscribe>\n' "$sub"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

# the plant writes the measured state and reads the agents' status (their inputs) and the goals
# sent to the team; every process announces its scenario digest on hello and reads the others'
# (docs/transport.md)
make_enclave plant "state hello" "status hello goal"
for i in $(seq 1 "$agents"); do
  make_enclave "agent_$i" "prediction status hello" "state prediction status hello"
done
make_enclave monitor "goal" "state prediction status hello"

echo "make-dds-security: keystore $ks (enclaves cotrans/plant, cotrans/agent_1..agent_$agents," \
  "cotrans/monitor; domains $dmin-$dmax; valid $days days)"
