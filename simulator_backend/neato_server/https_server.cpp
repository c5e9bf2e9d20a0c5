#include "simulator_backend/neato_server/https_server.hpp"

#include <openssl/pem.h>
#include <openssl/ssl.h>

#include <chrono>

namespace roboclean::sim {
namespace {

void count_handshakes(const SSL* ssl, int where, int /*ret*/) {
  if ((where & SSL_CB_HANDSHAKE_START) == 0) return;
  auto* counter = static_cast<std::atomic<uint64_t>*>(SSL_CTX_get_app_data(SSL_get_SSL_CTX(ssl)));
  if (counter != nullptr) ++*counter;
}

}  // namespace

Result<std::unique_ptr<HttpsServer>> HttpsServer::create(const std::string& cert_pem,
                                                         const std::string& key_pem,
                                                         HttpsOptions options) {
  BIO* cb = BIO_new_mem_buf(cert_pem.data(), int(cert_pem.size()));
  BIO* kb = BIO_new_mem_buf(key_pem.data(), int(key_pem.size()));
  X509* cert = PEM_read_bio_X509(cb, nullptr, nullptr, nullptr);
  EVP_PKEY* key = PEM_read_bio_PrivateKey(kb, nullptr, nullptr, nullptr);
  BIO_free(cb);
  BIO_free(kb);
  std::unique_ptr<HttpsServer> s(new HttpsServer);
  if (cert != nullptr && key != nullptr)
    s->server_ = std::make_unique<httplib::SSLServer>(cert, key);
  X509_free(cert);
  EVP_PKEY_free(key);
  if (!s->server_ || !s->server_->is_valid())
    return fail(Errc::Invalid, "TLS certificate or key does not load");
  s->options_ = options;
  SSL_CTX* ctx = s->server_->ssl_context();
  SSL_CTX_set_app_data(ctx, s->handshakes_.get());
  SSL_CTX_set_info_callback(ctx, &count_handshakes);
  const size_t threads = options.threads;
  s->server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  s->server_->set_keep_alive_max_count(1'000'000);
  s->server_->set_keep_alive_timeout(options.keep_alive_seconds);
  s->server_->set_read_timeout(options.read_timeout_seconds, 0);
  return s;
}

HttpsServer::~HttpsServer() {
  stop();
}

Result<int> HttpsServer::start() {
  port_ = options_.port == 0
              ? server_->bind_to_any_port(options_.host)
              : (server_->bind_to_port(options_.host, options_.port) ? options_.port : -1);
  if (port_ <= 0)
    return fail(Errc::Io, "cannot bind " + options_.host + ":" + std::to_string(options_.port));
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() does nothing until the listen thread runs, so wait (up to 5 s) for it.
  for (int i = 0; i < 5000 && !server_->is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return port_;
}

void HttpsServer::stop() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string HttpsServer::base_url() const {
  return "https://" + options_.host + ":" + std::to_string(port_);
}

}  // namespace roboclean::sim
